//! One policy's evaluations on several unseen boxes side by side (`trainer eval
//! --box-seeds`): a fixed yaw's rainflow Delta varies between boxes by 6-9 pp (sd) on the
//! paper's case (`reports/pilots/box-spread`), so one box says little about whether a
//! policy keeps its limit.

use super::EvalSummary;
use crate::error::{Error, Result};
use std::fmt::Write as _;

/// Parse box (or run) seeds given as "1-6", "1,3,5" or "1-3,7" for the command-line flag
/// `flag` (named in the error): `trainer eval --box-seeds`, `trainer reproduce --seeds` and
/// the examples' `--boxes`.
pub fn parse_seed_list(flag: &str, s: &str) -> Result<Vec<u64>> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || {
            Error::Usage(format!(
                "{flag}: '{part}' is not a seed or a range like 1-6"
            ))
        };
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (u64, u64) = (
                    a.trim().parse().map_err(|_| bad())?,
                    b.trim().parse().map_err(|_| bad())?,
                );
                if b < a {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().map_err(|_| bad())?),
        }
    }
    if out.is_empty() {
        return Err(Error::Usage(format!("{flag}: no seed given")));
    }
    Ok(out)
}

/// The fraction of the analysis region a policy must keep within Delta_max on a box to
/// count as within there (the studies' criterion, issue 18; the static reference of
/// `trainer reproduce`'s `attainable.rs` is held to it too).
pub const WITHIN_MIN: f64 = 0.95;

/// Markdown: one row per box (power gain, rainflow Delta, the fraction of the region within
/// `delta_max` by rainflow, the busiest turbine's yaw travel and reversals, the yaw caps),
/// then the mean gain and how many boxes are within the limit and within the caps.
pub fn boxes_markdown(rows: &[(u64, EvalSummary)], delta_max: Option<f64>) -> String {
    let mut md = String::from(
        "| box seed | power gain | Delta rainflow | within Delta_max (rainflow) | busiest turbine: travel, reversals | yaw caps |\n\
         |---|---|---|---|---|---|\n",
    );
    for (seed, s) in rows {
        let busiest = s
            .yaw
            .agents_max()
            .map_or("-".into(), |(t, r)| format!("{t:.0} deg/h, {r:.1} /h"));
        let caps = if s.yaw.turbines.is_empty() {
            "-"
        } else if s.yaw.exceeding().is_empty() {
            "yes"
        } else {
            "no"
        };
        let _ = writeln!(
            md,
            "| {seed} | {:+.2} % | {:+.1} pp | {} | {busiest} | {caps} |",
            100.0 * s.power_gain,
            s.rainflow.delta_pct_mean,
            delta_max.map_or("-".into(), |_| format!(
                "{:.0} %",
                100.0 * s.rainflow.within_limit
            )),
        );
    }
    let n = rows.len();
    let mean = rows.iter().map(|(_, s)| s.power_gain).sum::<f64>() / n.max(1) as f64;
    let within = rows
        .iter()
        .filter(|(_, s)| s.rainflow.within_limit >= WITHIN_MIN)
        .count();
    let caps = rows
        .iter()
        .filter(|(_, s)| !s.yaw.turbines.is_empty() && s.yaw.exceeding().is_empty())
        .count();
    let _ = write!(
        md,
        "\nMean power gain over the {n} boxes: {:+.2} %",
        100.0 * mean
    );
    if let Some(d) = delta_max {
        let _ = write!(
            md,
            "; within {d} pp over at least {:.0} % of the region on {within} of {n}",
            100.0 * WITHIN_MIN
        );
    }
    let _ = writeln!(md, "; every turbine within the yaw caps on {caps} of {n}.");
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary as `summary.toml` stores it, with one turbine.
    fn summary(gain: f64, delta: f64, within: f64, travel: f64) -> EvalSummary {
        let ok = travel <= 90.0;
        toml::from_str(&format!(
            "power_gain = {gain}\ndel_change = [0.0]\ndelta_pct_mean = {delta}\n\
             within_limit = {within}\nmean_yaw_deg = [5.0]\nspin_up_s = 700.0\n\
             analysis_steps = 201\nnon_ok_steps = 0\n\
             [surrogate]\ndel_change = [0.0]\ndelta_pct_mean = {delta}\ndelta_p5 = 0.0\n\
             delta_p95 = 0.0\nwithin_limit = {within}\n\
             [rainflow]\ndel_change = [0.0]\ndelta_pct_mean = {delta}\ndelta_p5 = 0.0\n\
             delta_p95 = 0.0\nwithin_limit = {within}\n\
             [yaw]\nmotion_threshold_deg = 0.001\nrate_deg_s = 0.25\n\
             max_travel_deg_per_h = 90.0\nmax_reversals_per_h = 12.0\nhours = 0.5\n\
             [[yaw.turbines]]\nagents_within_limits = {ok}\n\
             [yaw.turbines.agents]\ntravel_deg_per_h = {travel}\nreversals_per_h = 1.0\n\
             duty = 0.1\n[yaw.turbines.baseline]\ntravel_deg_per_h = 0.0\n\
             reversals_per_h = 0.0\nduty = 0.0\n"
        ))
        .expect("a summary")
    }

    #[test]
    fn the_table_counts_the_boxes_within_the_limit_and_the_caps() {
        let rows = [
            (1000, summary(0.04, 9.6, 0.96, 20.0)),
            (1001, summary(0.06, 14.1, 0.94, 200.0)),
            (1002, summary(0.02, -0.8, 1.0, 30.0)),
        ];
        let md = boxes_markdown(&rows, Some(20.0));
        assert!(
            md.contains("| 1001 | +6.00 % | +14.1 pp | 94 % | 200 deg/h, 1.0 /h | no |"),
            "{md}"
        );
        assert!(
            md.contains("Mean power gain over the 3 boxes: +4.00 %"),
            "{md}"
        );
        assert!(
            md.contains("within 20 pp over at least 95 % of the region on 2 of 3"),
            "{md}"
        );
        assert!(md.contains("yaw caps on 2 of 3"), "{md}");
        let free = boxes_markdown(&rows, None);
        assert!(!free.contains("within 20 pp"), "{free}");
        assert!(free.contains("| 1000 | +4.00 % | +9.6 pp | - |"), "{free}");
    }
}
