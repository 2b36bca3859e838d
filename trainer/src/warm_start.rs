//! The actors' warm start: the yaw offsets every actor commands at the first step, either
//! given (`train.warm_start_yaw_deg`) or found by a static-yaw search on training boxes
//! (`train.warm_start_static_boxes`).
//!
//! The search is the study's reference search (`static_yaw::search_mean`: a 5 deg grid, then
//! 1 deg around the best (`warm_start_static_grid_deg`), rainflow Delta averaged over 1000-3000 s after the spin-up) on the
//! first boxes of the training pool, so the evaluation box stays unseen; the setting with the
//! best mean gain whose mean Delta is at most `warm_start_static_margin x Delta_max` is the
//! start. Why a search on training boxes: a warm start taken from the study's box is a leak
//! (the pilots' (7, -21, 0), `reports/pilots/README.md`), and a constrained learner started
//! at yaw 0 has to cross the limit's whole budget to find a setting that a grid finds in
//! minutes.

use crate::config::Config;
use crate::error::{IoAt, Result};
use crate::static_yaw::{self, StaticPoint, StaticSearch};
use crate::{eval, train};
use std::fmt::Write as _;
use std::path::Path;

/// The study's evaluation protocol (`reproduce::plan`, full scale): simulated time after
/// the spin-up and the start of the analysis region, s.
const DURATION_S: f64 = 3000.0;
const ANALYSIS_FROM_S: f64 = 1000.0;

/// A setting must stay this far inside the yaw range: the warm start sets the actor's
/// output bias to atanh(yaw / limit), which is infinite at the limit.
const INSIDE_LIMIT: f64 = 0.98;

/// The actions (in [-1, 1], setpoint mode: yaw / yaw_limit) the actors start from, one per
/// turbine; `None` without a warm start. A static search writes its points and the chosen
/// setting to `<out>/warm_start.csv`.
pub fn actions(cfg: &Config, out: &Path) -> Result<Option<Vec<f64>>> {
    let limit = cfg.env.yaw_limit_deg;
    let yaw = if !cfg.train.warm_start_yaw_deg.is_empty() {
        cfg.train.warm_start_yaw_deg.clone()
    } else if cfg.train.warm_start_static_boxes > 0 {
        let best = searched_setting(cfg, out)?;
        let mut y = vec![0.0; cfg.env.n_turbines];
        y[0] = best.yaw0_deg;
        if y.len() > 1 {
            y[1] = best.yaw1_deg;
        }
        y.iter()
            .map(|v| v.clamp(-INSIDE_LIMIT * limit, INSIDE_LIMIT * limit))
            .collect()
    } else {
        return Ok(None);
    };
    Ok(Some(yaw.iter().map(|y| y / limit).collect()))
}

/// The file in the box cache that holds a finished search for this config's farm, boxes,
/// grid and limit: runs that differ only in their seed or learning settings (a study's three
/// seeds of one Delta_max) search once. The key is the FNV-1a hash of `[env]` with the keys
/// that do not change a static evaluation cleared, and of the search settings.
fn cache_path(cfg: &Config, limit: Option<f64>) -> std::path::PathBuf {
    let mut e = cfg.env.clone();
    e.n_env = 0;
    e.box_pool = 0;
    e.reset_interval = 0;
    e.warmup_steps = 0;
    e.box_cache = String::new();
    e.delta_max = crate::config::DeltaMax::Pct(0.0);
    let key = format!(
        "{}\nlimit = {limit:?}\nboxes = {}\ngrid = {:?}\nduration = {DURATION_S}\nanalysis_from = {ANALYSIS_FROM_S}\n",
        toml::to_string(&e).unwrap_or_default(),
        cfg.train.warm_start_static_boxes,
        cfg.train.warm_start_static_grid_deg,
    );
    Path::new(&cfg.env.box_cache).join(format!(
        "warm-start-search-{:016x}.csv",
        wakesteer_export::fnv1a64(key.as_bytes())
    ))
}

/// The limit a config's warm start searches under (pp; None: unconstrained).
fn search_limit(cfg: &Config) -> Option<f64> {
    cfg.env
        .delta_max
        .pct()
        .map(|d| d * cfg.train.warm_start_static_margin)
}

/// The cached search's chosen setting for `cfg`, if there is one.
fn cached_setting(cfg: &Config) -> Option<(StaticPoint, std::path::PathBuf)> {
    let cached = cache_path(cfg, search_limit(cfg));
    let best = chosen_row(&std::fs::read_to_string(&cached).ok()?)?;
    Some((best, cached))
}

/// The static search on the first `warm_start_static_boxes` training boxes (or its cached
/// result); the best setting under the margin (yaw 0 if none is under it).
fn searched_setting(cfg: &Config, out: &Path) -> Result<StaticPoint> {
    let path = out.join("warm_start.csv");
    if let Some((best, cached)) = cached_setting(cfg) {
        std::fs::copy(&cached, &path).at(&path)?;
        eprintln!(
            "warm start: ({}, {}) deg from the cached search {}",
            best.yaw0_deg,
            best.yaw1_deg,
            cached.display()
        );
        return Ok(best);
    }
    let envs = training_envs(cfg)?;
    let (best, text, _) = search_and_cache(cfg, &envs, &[], cfg.train.threads.max(1))?;
    std::fs::write(&path, text.as_bytes()).at(&path)?;
    Ok(best)
}

/// The developed evaluation environments of the first `warm_start_static_boxes` training
/// boxes.
fn training_envs(cfg: &Config) -> Result<Vec<crate::env::FarmEnv>> {
    (0..cfg.train.warm_start_static_boxes)
        .map(|k| {
            let turb = train::pool_box(cfg, cfg.env.box_seed + k as u64)?;
            Ok(eval::evaluation_env(cfg, turb)?)
        })
        .collect()
}

/// Search for `cfg`'s limit on `envs` (taking the settings in `known` as they are), write the
/// result into the box cache; the best setting, the file's text and the points.
fn search_and_cache(
    cfg: &Config,
    envs: &[crate::env::FarmEnv],
    known: &[StaticPoint],
    threads: usize,
) -> Result<(StaticPoint, String, Vec<StaticPoint>)> {
    let limit = search_limit(cfg);
    let t0 = std::time::Instant::now();
    eprintln!(
        "warm start: static-yaw search on {} training box(es), limit {}",
        envs.len(),
        limit.map_or("none".to_string(), |l| format!("{l:.1} pp"))
    );
    let [coarse_deg, fine_deg] = cfg.train.warm_start_static_grid_deg;
    let s = StaticSearch {
        coarse_deg,
        fine_deg,
        duration_s: DURATION_S,
        analysis_from_s: ANALYSIS_FROM_S,
        threads,
    };
    let pts = static_yaw::search_mean_with(
        envs,
        cfg.env.yaw_limit_deg,
        cfg.env.control_interval_s,
        &[limit],
        &s,
        known,
    )?;
    let best = static_yaw::best_under(&pts, limit).unwrap_or(StaticPoint {
        yaw0_deg: 0.0,
        yaw1_deg: 0.0,
        power_gain: 0.0,
        delta_rainflow_pct: 0.0,
    });
    let mut text = String::from("yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct,chosen\n");
    for p in &pts {
        let _ = writeln!(
            text,
            "{},{},{:.6},{:.4},{}",
            p.yaw0_deg,
            p.yaw1_deg,
            p.power_gain,
            p.delta_rainflow_pct,
            u8::from(p == &best)
        );
    }
    // Into the cache under a name of this process's own, then renamed: a run reading it
    // never sees half a file. A cache that cannot be written only costs a later search.
    let cached = cache_path(cfg, limit);
    let tmp = cached.with_extension(format!("csv.part-{}", std::process::id()));
    if std::fs::write(&tmp, text.as_bytes()).is_ok() && std::fs::rename(&tmp, &cached).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    eprintln!(
        "warm start: ({}, {}) deg, mean gain {:+.2} %, mean Delta {:+.1} pp; {} points in {:.0} s",
        best.yaw0_deg,
        best.yaw1_deg,
        100.0 * best.power_gain,
        best.delta_rainflow_pct,
        pts.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok((best, text, pts))
}

/// Search, before a study's runs start, every warm start its run configs need that is not
/// cached yet, on `threads` threads in this one process: configs on the same boxes share
/// the settings already simulated (`search_mean_with`; the same result as searching each
/// alone), and two runs started together do not search the same thing twice.
pub fn prepare(cfgs: &[Config], threads: usize) -> Result<()> {
    let todo: Vec<&Config> = cfgs
        .iter()
        .filter(|c| c.train.warm_start_static_boxes > 0 && cached_setting(c).is_none())
        .collect();
    // Groups of configs on the same boxes and protocol: the cache key without the limit.
    let mut done: Vec<(
        std::path::PathBuf,
        Vec<crate::env::FarmEnv>,
        Vec<StaticPoint>,
    )> = Vec::new();
    for cfg in todo {
        if cached_setting(cfg).is_some() {
            continue; // a config of the same limit earlier in the list
        }
        let key = cache_path(cfg, None);
        let i = match done.iter().position(|(k, _, _)| *k == key) {
            Some(i) => i,
            None => {
                done.push((key, training_envs(cfg)?, Vec::new()));
                done.len() - 1
            }
        };
        let (_, envs, known) = &mut done[i];
        let (_, _, pts) = search_and_cache(cfg, envs, known, threads)?;
        for p in pts {
            if !known.contains(&p) {
                known.push(p);
            }
        }
    }
    Ok(())
}

/// The row marked `chosen` in a search file (None if the file is not one).
fn chosen_row(text: &str) -> Option<StaticPoint> {
    let mut lines = text.lines();
    if lines.next()? != "yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct,chosen" {
        return None;
    }
    lines.find_map(|l| {
        let v: Vec<f64> = l
            .split(',')
            .map(|x| x.parse().ok())
            .collect::<Option<_>>()?;
        (v.len() == 5 && v[4] == 1.0).then(|| StaticPoint {
            yaw0_deg: v[0],
            yaw1_deg: v[1],
            power_gain: v[2],
            delta_rainflow_pct: v[3],
        })
    })
}
