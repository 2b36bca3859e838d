//! The deployable static reference: for each Delta_max, the static setting a user would pick
//! without seeing the evaluation box (the best mean gain under the limit on the first
//! [`TRAINING_BOXES`] boxes of the training pool), then evaluated on the evaluation box.
//!
//! Why beside the upper reference (the best static setting searched on the evaluation box
//! itself): Delta under yaw depends strongly on the box. On the paper's case the same setting
//! reads 16 pp on the training boxes and 23 pp on the study's box ((-5, 15) deg), or 18 and
//! 10 pp ((5, -30) deg), so the upper reference picks the settings whose loads happen to be
//! low on that one box, which no policy trained elsewhere can know. A learned policy is
//! compared with both.
//!
//! Files: `<out>/static_training_boxes.csv` (the search, gain and Delta the means over the
//! boxes) and `<out>/static_deployed.csv` (per limit: the chosen setting, its training-box
//! means and its evaluation on the evaluation box).

use super::plan::Study;
use crate::error::{IoAt, Result};
use crate::static_yaw::{self, StaticPoint};
use crate::{eval, train};
use std::fmt::Write as _;
use std::path::Path;

/// Training boxes the deployable setting is chosen on (the pool's first, box seeds
/// `env.box_seed ..`).
pub const TRAINING_BOXES: usize = 3;

const DEPLOYED_HEADER: &str =
    "delta_max,yaw0_deg,yaw1_deg,train_power_gain,train_delta_rainflow_pct,power_gain,delta_rainflow_pct";

/// One limit's deployable setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deployed {
    /// The limit, pp (None: unconstrained).
    pub limit: Option<f64>,
    /// The setting with its mean gain and Delta over the training boxes.
    pub on_training: StaticPoint,
    /// The same setting on the evaluation box.
    pub on_eval: StaticPoint,
}

/// The deployable settings (cached in `<out>/static_deployed.csv`); with `compute` false only
/// the cached ones (none if there are none, or the study skips its static reference).
pub fn deployable_static(out: &Path, threads: usize, compute: bool) -> Result<Vec<Deployed>> {
    let path = out.join("static_deployed.csv");
    let cached = read_deployed(&path);
    if !cached.is_empty() {
        return Ok(cached);
    }
    let study = Study::load(out)?;
    if study.static_coarse_deg <= 0.0 || !compute {
        return Ok(Vec::new());
    }
    let cfg = study.base()?;
    let s = study.static_search(threads);
    let envs = (0..TRAINING_BOXES.min(cfg.env.box_pool.max(1)))
        .map(|k| {
            Ok(eval::evaluation_env(
                &cfg,
                train::pool_box(&cfg, cfg.env.box_seed + k as u64)?,
            )?)
        })
        .collect::<Result<Vec<_>>>()?;
    let mut limits: Vec<Option<f64>> = vec![None];
    limits.extend(study.delta_max.iter().filter_map(|d| d.pct().map(Some)));
    let pts = static_yaw::search_mean(
        &envs,
        cfg.env.yaw_limit_deg,
        cfg.env.control_interval_s,
        &limits,
        &s,
    )?;
    let search = out.join("static_training_boxes.csv");
    std::fs::write(&search, super::orchestrate::static_csv(&pts)).at(&search)?;
    let eval_env = eval::evaluation_env(&cfg, train::pool_box(&cfg, study.eval_box_seed)?)?;
    let mut deployed = Vec::new();
    for l in limits {
        if let Some(p) = static_yaw::best_under(&pts, l) {
            let e = static_yaw::evaluate_point(
                &eval_env,
                [p.yaw0_deg, p.yaw1_deg],
                cfg.env.control_interval_s,
                &s,
            )?;
            deployed.push(Deployed {
                limit: l,
                on_training: p,
                on_eval: e,
            });
        }
    }
    let mut text = format!("{DEPLOYED_HEADER}\n");
    for d in &deployed {
        let _ = writeln!(
            text,
            "{},{},{},{:.6},{:.4},{:.6},{:.4}",
            d.limit.map_or("none".into(), |l| l.to_string()),
            d.on_training.yaw0_deg,
            d.on_training.yaw1_deg,
            d.on_training.power_gain,
            d.on_training.delta_rainflow_pct,
            d.on_eval.power_gain,
            d.on_eval.delta_rainflow_pct
        );
    }
    std::fs::write(&path, text).at(&path)?;
    Ok(deployed)
}

/// The deployable settings of a `static_deployed.csv` (none if missing or not one).
pub fn read_deployed(path: &Path) -> Vec<Deployed> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let mut lines = text.lines();
    if lines.next() != Some(DEPLOYED_HEADER) {
        return Vec::new();
    }
    lines
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() != 7 {
                return None;
            }
            let limit = if f[0] == "none" {
                None
            } else {
                Some(f[0].parse().ok()?)
            };
            let v: Vec<f64> = f[1..]
                .iter()
                .map(|x| x.parse().ok())
                .collect::<Option<_>>()?;
            let at = |g, d| StaticPoint {
                yaw0_deg: v[0],
                yaw1_deg: v[1],
                power_gain: g,
                delta_rainflow_pct: d,
            };
            Some(Deployed {
                limit,
                on_training: at(v[2], v[3]),
                on_eval: at(v[4], v[5]),
            })
        })
        .collect()
}
