//! The static reference under the evaluation's own criterion: for each Delta_max, the best
//! setting of the upper reference's grid whose rainflow Delta stays within the limit over
//! at least [`WITHIN_MIN`] of the analysis region on the evaluation box, the fraction a
//! learned policy is held to.
//!
//! Why beside the upper reference: that one constrains the *mean* Delta, so its settings
//! sit at their limit and spend about half the region above it (on the paper's case 52, 49
//! and 62 % within 10, 20 and 30 pp). A learned policy asked to stay within over 95 % of the
//! region competes with this one, which knows the evaluation box too: it is the most a
//! fixed yaw can reach under the same criterion, not a setting a user could choose.
//!
//! The search walks the grid's settings whose mean Delta is within the limit (a setting over
//! it on average is not within over 95 % of the region unless its Delta is very skewed;
//! those are not tried), best gain first, and simulates them until one meets the criterion.
//! File: `<out>/static_attainable.csv`.

use super::plan::Study;
use crate::error::{IoAt, Result};
use crate::static_yaw::{self, StaticPoint};
use crate::{eval, train};
use std::fmt::Write as _;
use std::path::Path;
use wakesteer_sim::parallel::map_in_order;

pub use crate::eval::WITHIN_MIN;

const HEADER: &str =
    "delta_max,yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct,within_rainflow,settings_tried";

/// One limit's attainable static setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attainable {
    /// The limit, pp.
    pub limit: f64,
    /// The setting on the evaluation box (gain and mean Delta as in the grid).
    pub point: StaticPoint,
    /// Its fraction of the analysis region with rainflow Delta <= the limit.
    pub within: f64,
    /// Settings simulated to find it (the better ones missed the criterion).
    pub tried: usize,
}

/// The grid's settings worth trying under `limit`, best gain first (ties in grid order).
pub fn candidates(pts: &[StaticPoint], limit: f64) -> Vec<StaticPoint> {
    let mut c: Vec<StaticPoint> = pts
        .iter()
        .copied()
        .filter(|p| p.delta_rainflow_pct <= limit)
        .collect();
    c.sort_by(|a, b| b.power_gain.total_cmp(&a.power_gain));
    c
}

/// The first of `candidates` (in order) whose `within` (computed `threads` at a time by
/// `within_of`) is at least [`WITHIN_MIN`], with that fraction and the number tried.
pub fn first_within<E>(
    candidates: &[StaticPoint],
    threads: usize,
    within_of: impl Fn(&StaticPoint) -> std::result::Result<f64, E> + Sync,
) -> std::result::Result<Option<(StaticPoint, f64, usize)>, E>
where
    E: Send,
{
    let step = threads.max(1);
    for (k, chunk) in candidates.chunks(step).enumerate() {
        let within = map_in_order(chunk, threads, &within_of);
        for (i, (p, w)) in chunk.iter().zip(within).enumerate() {
            let w = w?;
            if w >= WITHIN_MIN {
                return Ok(Some((*p, w, k * step + i + 1)));
            }
        }
    }
    Ok(None)
}

/// The attainable settings (cached in `<out>/static_attainable.csv`) for the upper
/// reference's grid `pts`; with `compute` false only the cached ones.
pub fn attainable_static(
    out: &Path,
    pts: &[StaticPoint],
    threads: usize,
    compute: bool,
) -> Result<Vec<Attainable>> {
    let path = out.join("static_attainable.csv");
    let cached = read_attainable(&path);
    if !cached.is_empty() || !compute || pts.is_empty() {
        return Ok(cached);
    }
    let study = Study::load(out)?;
    let cfg = study.base()?;
    let env = eval::evaluation_env(&cfg, train::pool_box(&cfg, study.eval_box_seed)?)?;
    let s = study.static_search(threads);
    let mut found = Vec::new();
    for limit in study.delta_max.iter().filter_map(|d| d.pct()) {
        let c = candidates(pts, limit);
        let hit = first_within(&c, threads, |p| {
            static_yaw::evaluate_point_series(
                &env,
                [p.yaw0_deg, p.yaw1_deg],
                cfg.env.control_interval_s,
                &s,
            )
            .map(|(_, series)| eval::within_fraction(&series, Some(limit)))
        })?;
        if let Some((point, within, tried)) = hit {
            found.push(Attainable {
                limit,
                point,
                within,
                tried,
            });
        }
    }
    let mut text = format!("{HEADER}\n");
    for a in &found {
        let _ = writeln!(
            text,
            "{},{},{},{:.6},{:.4},{:.4},{}",
            a.limit,
            a.point.yaw0_deg,
            a.point.yaw1_deg,
            a.point.power_gain,
            a.point.delta_rainflow_pct,
            a.within,
            a.tried
        );
    }
    std::fs::write(&path, text).at(&path)?;
    Ok(found)
}

/// The settings of a `static_attainable.csv` (none if missing or not one).
pub fn read_attainable(path: &Path) -> Vec<Attainable> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let mut lines = text.lines();
    if lines.next() != Some(HEADER) {
        return Vec::new();
    }
    lines
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|x| x.parse().ok())
                .collect::<Option<_>>()?;
            (v.len() == 7).then(|| Attainable {
                limit: v[0],
                point: StaticPoint {
                    yaw0_deg: v[1],
                    yaw1_deg: v[2],
                    power_gain: v[3],
                    delta_rainflow_pct: v[4],
                },
                within: v[5],
                tried: v[6] as usize,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(g: f64, d: f64) -> StaticPoint {
        StaticPoint {
            yaw0_deg: g,
            yaw1_deg: -d,
            power_gain: g,
            delta_rainflow_pct: d,
        }
    }

    #[test]
    fn candidates_are_the_settings_within_on_average_best_gain_first() {
        let pts = [p(0.05, 3.0), p(0.12, 25.0), p(0.10, 19.0), p(0.08, 20.0)];
        let c = candidates(&pts, 20.0);
        let gains: Vec<f64> = c.iter().map(|x| x.power_gain).collect();
        assert_eq!(gains, vec![0.10, 0.08, 0.05]);
    }

    #[test]
    fn the_first_setting_meeting_the_criterion_is_taken_whatever_the_thread_count() {
        let c = [p(0.10, 19.0), p(0.09, 15.0), p(0.08, 10.0), p(0.07, 5.0)];
        // Within fractions by setting: only the third and fourth meet 95 %.
        let within = |x: &StaticPoint| -> std::result::Result<f64, ()> {
            Ok(match x.delta_rainflow_pct as i64 {
                19 => 0.49,
                15 => 0.94,
                10 => 0.95,
                _ => 1.0,
            })
        };
        for threads in [1, 2, 3] {
            let (pt, w, tried) = first_within(&c, threads, within).unwrap().unwrap();
            assert_eq!(
                (pt.power_gain, w, tried),
                (0.08, 0.95, 3),
                "threads {threads}"
            );
        }
        let none = first_within(&c[..2], 2, within).unwrap();
        assert!(none.is_none());
    }

    #[test]
    fn the_csv_reads_back() {
        let dir = std::env::temp_dir().join(format!("wakesteer-attainable-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("static_attainable.csv");
        let a = Attainable {
            limit: 20.0,
            point: StaticPoint {
                yaw0_deg: 5.0,
                yaw1_deg: -30.0,
                power_gain: 0.08911,
                delta_rainflow_pct: 10.3605,
            },
            within: 0.9701,
            tried: 12,
        };
        std::fs::write(
            &path,
            format!("{HEADER}\n20,5,-30,0.089110,10.3605,0.9701,12\n"),
        )
        .unwrap();
        assert_eq!(read_attainable(&path), vec![a]);
        std::fs::write(&path, "something else\n").unwrap();
        assert!(read_attainable(&path).is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
