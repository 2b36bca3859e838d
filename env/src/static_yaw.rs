//! The static-yaw upper reference of `trainer reproduce`: the best fixed yaw offsets of the
//! first two turbines on the evaluation box, found on the same simulator and protocol as the
//! evaluation (developed flow at zero yaw, setpoints reached at the rate limit, analysis
//! region from `analysis_from_s`), with and without a limit on the rainflow Delta.
//!
//! The search: a grid over [-yaw_limit, yaw_limit] for both turbines at `coarse_deg`, then a
//! `fine_deg` grid of +-`coarse_deg / 2` around the best point of each objective
//! (unconstrained, and each Delta_max). Points are independent, so they run on worker threads.

use crate::env::FarmEnv;
use crate::error::{Error, Result};
use wakesteer_sim::parallel::map_in_order;

/// One static setting's evaluation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticPoint {
    /// Yaw offset of turbine 0, deg.
    pub yaw0_deg: f64,
    /// Yaw offset of turbine 1, deg.
    pub yaw1_deg: f64,
    /// Mean farm power gain over the greedy baseline in the analysis region, fraction.
    pub power_gain: f64,
    /// Mean max-to-max Delta from 10-minute sliding-window rainflow DEL, pp.
    pub delta_rainflow_pct: f64,
}

/// Search settings.
#[derive(Clone, Copy, Debug)]
pub struct StaticSearch {
    /// Coarse grid step, deg.
    pub coarse_deg: f64,
    /// Refinement step, deg.
    pub fine_deg: f64,
    /// Simulated time after the spin-up, s.
    pub duration_s: f64,
    /// Start of the analysis region, s.
    pub analysis_from_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// Run one static setting from (a copy of) the developed environment.
pub fn evaluate_point(
    env: &FarmEnv,
    yaw: [f64; 2],
    control_interval_s: f64,
    s: &StaticSearch,
) -> Result<StaticPoint> {
    Ok(evaluate_point_series(env, yaw, control_interval_s, s)?.0)
}

/// [`evaluate_point`] and the rainflow Delta of every control step in the analysis region,
/// pp, in time order (for the fraction of the region within a limit, as the policy
/// evaluation reports it).
pub fn evaluate_point_series(
    env: &FarmEnv,
    yaw: [f64; 2],
    control_interval_s: f64,
    s: &StaticSearch,
) -> Result<(StaticPoint, Vec<f64>)> {
    let mut env = env.clone();
    let n = env.agents_farm().turbines().len();
    let mut setpoints = vec![0.0; n];
    setpoints[0] = yaw[0];
    if n > 1 {
        setpoints[1] = yaw[1];
    }
    let steps = (s.duration_s / control_interval_s).round() as usize;
    let (mut pa, mut pb, mut delta) = (0.0, 0.0, 0.0);
    let mut series = Vec::new();
    for k in 0..steps {
        let r = env
            .step_setpoints(&setpoints)
            .map_err(|source| Error::Env {
                at: format!("static yaw {yaw:?}, step {k}"),
                source,
            })?;
        let t = (k + 1) as f64 * control_interval_s;
        if t >= s.analysis_from_s {
            pa += r.power_agent_kw;
            pb += r.power_baseline_kw;
            let d = r
                .rainflow
                .as_ref()
                .ok_or_else(|| Error::Config("the static-yaw search needs the load model".into()))?
                .delta_pct;
            delta += d;
            series.push(d);
        }
    }
    let point = StaticPoint {
        yaw0_deg: yaw[0],
        yaw1_deg: yaw[1],
        power_gain: if pb > 0.0 { pa / pb - 1.0 } else { 0.0 },
        delta_rainflow_pct: delta / series.len().max(1) as f64,
    };
    Ok((point, series))
}

fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as i64;
    (0..=n).map(|k| lo + k as f64 * step).collect()
}

/// The best point under `limit` (mean rainflow Delta <= limit pp; `None`: unconstrained).
pub fn best_under(points: &[StaticPoint], limit: Option<f64>) -> Option<StaticPoint> {
    points
        .iter()
        .filter(|p| limit.is_none_or(|l| p.delta_rainflow_pct <= l))
        .max_by(|a, b| a.power_gain.total_cmp(&b.power_gain))
        .copied()
}

/// Every point evaluated (coarse grid, then the refinements), in evaluation order.
pub fn search(
    env: &FarmEnv,
    yaw_limit_deg: f64,
    control_interval_s: f64,
    limits: &[Option<f64>],
    s: &StaticSearch,
) -> Result<Vec<StaticPoint>> {
    search_mean(
        std::slice::from_ref(env),
        yaw_limit_deg,
        control_interval_s,
        limits,
        s,
    )
}

/// [`search`] over several boxes at once: each setting's gain and Delta are the means over
/// `envs` (one developed environment per box). A warm start searched on a few training
/// boxes (`train.warm_start_static_boxes`) is less tied to one box's loads than one
/// searched on a single box: the same policy's rainflow Delta spreads by about 10 pp
/// between boxes of one condition (`reports/pilots/README.md`).
pub fn search_mean(
    envs: &[FarmEnv],
    yaw_limit_deg: f64,
    control_interval_s: f64,
    limits: &[Option<f64>],
    s: &StaticSearch,
) -> Result<Vec<StaticPoint>> {
    search_mean_with(envs, yaw_limit_deg, control_interval_s, limits, s, &[])
}

/// [`search_mean`] that takes the settings in `known` (from an earlier search on the same
/// boxes and protocol, in memory) instead of simulating them again: the result is the same
/// as without them, bit for bit, and searches for several limits share their coarse grid.
pub fn search_mean_with(
    envs: &[FarmEnv],
    yaw_limit_deg: f64,
    control_interval_s: f64,
    limits: &[Option<f64>],
    s: &StaticSearch,
    known: &[StaticPoint],
) -> Result<Vec<StaticPoint>> {
    if envs.is_empty() {
        return Err(Error::Config(
            "the static-yaw search needs at least one box".into(),
        ));
    }
    let axis = grid(-yaw_limit_deg, yaw_limit_deg, s.coarse_deg);
    let coarse: Vec<[f64; 2]> = axis
        .iter()
        .flat_map(|&a| axis.iter().map(move |&b| [a, b]))
        .collect();
    let same = |p: &StaticPoint, y: &[f64; 2]| p.yaw0_deg == y[0] && p.yaw1_deg == y[1];
    let run = |pts: Vec<[f64; 2]>| -> Result<Vec<StaticPoint>> {
        let jobs: Vec<([f64; 2], usize)> = pts
            .iter()
            .filter(|y| !known.iter().any(|p| same(p, y)))
            .flat_map(|&y| (0..envs.len()).map(move |k| (y, k)))
            .collect();
        let pb = wakesteer_plot::progress::bar(jobs.len() as u64, "static-yaw search (points)");
        let each: Vec<StaticPoint> = map_in_order(&jobs, s.threads, |(y, k)| {
            let p = evaluate_point(&envs[*k], *y, control_interval_s, s);
            pb.inc(1);
            p
        })
        .into_iter()
        .collect::<Result<_>>()?;
        pb.finish_and_clear();
        let n = envs.len() as f64;
        let mut new = each.chunks(envs.len()).map(|c| StaticPoint {
            yaw0_deg: c[0].yaw0_deg,
            yaw1_deg: c[0].yaw1_deg,
            power_gain: c.iter().map(|p| p.power_gain).sum::<f64>() / n,
            delta_rainflow_pct: c.iter().map(|p| p.delta_rainflow_pct).sum::<f64>() / n,
        });
        // In the order asked, known settings taken as they are.
        Ok(pts
            .iter()
            .map(|y| match known.iter().find(|p| same(p, y)) {
                Some(p) => *p,
                None => new.next().expect("one mean per simulated setting"),
            })
            .collect())
    };
    let mut points = run(coarse)?;
    let mut centres: Vec<[f64; 2]> = limits
        .iter()
        .filter_map(|l| best_under(&points, *l))
        .map(|p| [p.yaw0_deg, p.yaw1_deg])
        .collect();
    centres.dedup();
    let mut fine: Vec<[f64; 2]> = Vec::new();
    for c in centres {
        // Half a coarse step either side (in whole fine steps): the best point between the
        // coarse neighbours is inside.
        let half = (0.5 * s.coarse_deg / s.fine_deg).floor() * s.fine_deg;
        for a in grid(c[0] - half, c[0] + half, s.fine_deg) {
            for b in grid(c[1] - half, c[1] + half, s.fine_deg) {
                let y = [a, b];
                let inside = a.abs() <= yaw_limit_deg + 1e-9 && b.abs() <= yaw_limit_deg + 1e-9;
                let seen = points
                    .iter()
                    .map(|p| [p.yaw0_deg, p.yaw1_deg])
                    .chain(fine.iter().copied())
                    .any(|q| (q[0] - a).abs() < 1e-9 && (q[1] - b).abs() < 1e-9);
                if inside && !seen {
                    fine.push(y);
                }
            }
        }
    }
    points.extend(run(fine)?);
    Ok(points)
}
