//! How much a static yaw setting's load increase depends on the turbulence box, and whether
//! anything the agents observe tells the boxes apart: the evidence behind
//! `reports/pilots/box-spread`.
//!
//! ```text
//! cargo build --release -p wakesteer-env --example box_spread
//! target/release/examples/box_spread --config configs/paper.toml \
//!     --settings 5:-21,-5:21,7:-21,-7:21,30:-30,-30:30 \
//!     --boxes 1-60,1000-1002,2000-2003 [--threads 2] > box_spread.csv
//! ```
//!
//! Per box, first zero yaw for 3000 s from the developed flow, to read what turbine 0's
//! observation shows over the analysis region (from 1000 s): the mean of its wind-direction
//! and wind-speed features, unscaled with the blob header's ranges. Then each setting
//! (`yaw0:yaw1`, the last turbine at 0) with the study's static protocol
//! (`static_yaw::evaluate_point`: 3000 s, analysis from 1000 s, mean rainflow Delta).
//! Output, one row per box and setting:
//! `box_seed,wd_obs_deg,ws_obs_ms,yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct,`
//! `within_10pp,within_20pp,within_30pp` (the last three: the fraction of the analysis
//! region's control steps whose rainflow Delta is within 10, 20, 30 pp, as `trainer eval`
//! reports a policy's). `--grid <static_yaw.csv>` takes the settings from a study's static
//! grid instead of `--settings`.
//!
//! The figure, from that CSV (no simulation): one histogram per setting of Delta over the
//! training pool's boxes (seeds below 1000), with the setting's limit and its value on the
//! study's box (seed 1000):
//!
//! ```text
//! target/release/examples/box_spread --from-csv box_spread.csv --png box_spread.png \
//!     --settings 5:-21:10,7:-21:20,30:-30:30
//! ```

use std::path::{Path, PathBuf};
use wakesteer_env::config::Config;
use wakesteer_env::env::header_for;
use wakesteer_env::episodes::pool_box;
use wakesteer_env::eval::many_boxes::parse_seed_list;
use wakesteer_env::eval::{evaluation_env, within_fraction};
use wakesteer_env::static_yaw::{evaluate_point_series, StaticSearch};
use wakesteer_export::{Provenance, Source};
use wakesteer_plot::{histogram_png, HistPanel};
use wakesteer_sim::parallel::map_in_order;

type Failure = Box<dyn std::error::Error + Send + Sync>;

/// A setting: yaw offsets of turbines 0 and 1, deg, and the limit the figure marks, pp.
type Setting = ([f64; 2], Option<f64>);

/// `1-3,7` -> 1, 2, 3, 7.
/// `5:-21,-5:21:10` -> ([5, -21], None), ([-5, 21], Some(10)): yaw offsets, deg, and the
/// limit the figure marks, pp.
fn parse_settings(s: &str) -> Result<Vec<Setting>, Failure> {
    s.split(',')
        .map(|p| {
            let f: Vec<&str> = p.split(':').map(str::trim).collect();
            match f.as_slice() {
                [a, b] => Ok(([a.parse()?, b.parse()?], None)),
                [a, b, l] => Ok(([a.parse()?, b.parse()?], Some(l.parse()?))),
                _ => Err(format!("setting {p:?} is not yaw0:yaw1[:limit]").into()),
            }
        })
        .collect()
}

/// The settings of a `static_yaw.csv` (`yaw0_deg,yaw1_deg,...` after a header).
fn read_grid(path: &Path) -> Result<Vec<Setting>, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            if f.len() < 2 {
                return Err(format!("{}: {l:?} is not yaw0,yaw1,...", path.display()).into());
            }
            Ok(([f[0].parse()?, f[1].parse()?], None))
        })
        .collect()
}

/// The figure from a CSV this example wrote.
fn figure(csv: &Path, png: &Path, settings: &[Setting]) -> Result<(), Failure> {
    let text = std::fs::read_to_string(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let rows: Vec<(u64, [f64; 2], f64)> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() < 7 {
                return Err(format!("{}: {l:?} has fewer than 7 fields", csv.display()).into());
            }
            Ok((f[0].parse()?, [f[3].parse()?, f[4].parse()?], f[6].parse()?))
        })
        .collect::<Result<_, Failure>>()?;
    let titles: Vec<String> = settings
        .iter()
        .map(|(y, _)| format!("yaw ({:+}, {:+}, 0) deg", y[0], y[1]))
        .collect();
    let panels = settings
        .iter()
        .zip(&titles)
        .map(|((yaw, limit), title)| {
            let of = |pick: &dyn Fn(u64) -> bool| -> Vec<f64> {
                rows.iter()
                    .filter(|r| r.1 == *yaw && pick(r.0))
                    .map(|r| r.2)
                    .collect()
            };
            let pool = of(&|b| b < 1000);
            let mut vlines = Vec::new();
            if let Some(l) = limit {
                let within = pool.iter().filter(|d| **d <= *l).count();
                vlines.push((
                    format!("limit {l} pp: within on {within} of {}", pool.len()),
                    *l,
                    99,
                ));
            }
            if let Some(d) = of(&|b| b == 1000).first() {
                vlines.push((format!("study's box (1000): {d:+.1} pp"), *d, 1));
            }
            HistPanel {
                title,
                x_label: "mean rainflow Delta over the analysis region [pp]",
                y_label: "fraction of training boxes",
                values: pool,
                bins: 16,
                vlines,
            }
        })
        .collect::<Vec<_>>();
    histogram_png(png, &panels)?;
    Ok(())
}

fn main() -> Result<(), Failure> {
    let (mut config, mut settings, mut boxes, mut threads) =
        (PathBuf::new(), Vec::new(), Vec::new(), 2usize);
    let (mut from_csv, mut png) = (None::<PathBuf>, None::<PathBuf>);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--config" => config = value()?.into(),
            "--settings" => settings = parse_settings(&value()?)?,
            "--boxes" => boxes = parse_seed_list("--boxes", &value()?)?,
            "--grid" => settings = read_grid(Path::new(&value()?))?,
            "--threads" => threads = value()?.parse()?,
            "--from-csv" => from_csv = Some(value()?.into()),
            "--png" => png = Some(value()?.into()),
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    if let (Some(csv), Some(png)) = (&from_csv, &png) {
        return figure(csv, png, &settings);
    }
    if boxes.is_empty() || settings.is_empty() {
        return Err("--boxes and --settings each need at least one entry".into());
    }
    let (cfg, _) = Config::load(&config)?;
    let ranges = header_for(
        &cfg.env,
        Provenance {
            source: Source::Trained,
            config_hash: 0,
            seed: 0,
            train_steps: 0,
            delta_max_pct: None,
        },
    )
    .obs_ranges;
    let unscale = |i: usize, s: f64| {
        let r = ranges[i];
        f64::from(r.lo) + (s + 1.0) / 2.0 * f64::from(r.hi - r.lo)
    };
    let search = StaticSearch {
        coarse_deg: 0.0,
        fine_deg: 0.0,
        duration_s: 3000.0,
        analysis_from_s: 1000.0,
        threads: 1,
    };
    let dt = cfg.env.control_interval_s;
    println!(
        "box_seed,wd_obs_deg,ws_obs_ms,yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct,\
         within_10pp,within_20pp,within_30pp"
    );
    let rows = map_in_order(&boxes, threads, |&seed| -> Result<String, String> {
        let env = evaluation_env(&cfg, pool_box(&cfg, seed).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
        let mut observed = env.clone();
        let zero = vec![0.0; cfg.env.n_turbines];
        let steps = (search.duration_s / dt).round() as usize;
        let (mut wd, mut ws, mut k) = (0.0, 0.0, 0usize);
        for i in 0..steps {
            let r = observed
                .step_setpoints(&zero)
                .map_err(|e| format!("box {seed}, step {i}: {e:?}"))?;
            if (i + 1) as f64 * dt >= search.analysis_from_s {
                // Features 2 and 0: the newest wind-direction and wind-speed samples.
                wd += f64::from(r.obs[0][2]);
                ws += f64::from(r.obs[0][0]);
                k += 1;
            }
        }
        let (wd, ws) = (unscale(2, wd / k as f64), unscale(0, ws / k as f64));
        let mut lines = String::new();
        for (yaw, _) in &settings {
            let (p, series) =
                evaluate_point_series(&env, *yaw, dt, &search).map_err(|e| e.to_string())?;
            let within = |limit: f64| within_fraction(&series, Some(limit));
            lines += &format!(
                "{seed},{wd:.4},{ws:.4},{},{},{:.6},{:.4},{:.4},{:.4},{:.4}\n",
                p.yaw0_deg,
                p.yaw1_deg,
                p.power_gain,
                p.delta_rainflow_pct,
                within(10.0),
                within(20.0),
                within(30.0)
            );
        }
        eprintln!("box {seed} done");
        Ok(lines)
    });
    for r in rows {
        print!("{}", r?);
    }
    Ok(())
}
