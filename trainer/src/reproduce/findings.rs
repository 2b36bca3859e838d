//! "The paper's findings, checked": the report's section that tests the paper's five
//! statements on the study's runs (every policy above the baseline, relaxed limits give more
//! power, the penalty's activity over training, the limits respected on the unseen box, the
//! front turbine's DEL down when unconstrained), and the comparison with the best static yaw.

use super::figures::BINS;
use super::results::{binned, mean_std, Report};
use crate::static_yaw;
use std::fmt::Write as _;

/// The findings section, appended to `md`.
pub fn findings(rep: &Report, md: &mut String) {
    md.push_str("## The paper's findings, checked\n\n");
    let (total_steps, bins) = (rep.total_steps, BINS);
    let best_free = static_yaw::best_under(&rep.static_pts, None);
    // The paper's findings, checked.
    let all_above = rep.results.iter().all(|r| r.eval.power_gain > 0.0);
    let worst = rep
        .results
        .iter()
        .map(|r| r.eval.power_gain)
        .fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        md,
        "1. *Every policy above the baseline's power*: {} (lowest gain of any run {:+.2} %).",
        if all_above {
            "**agrees**"
        } else {
            "**does not agree**"
        },
        100.0 * worst
    );
    let ordered: Vec<(f64, f64)> = rep
        .groups
        .iter()
        .map(|g| {
            (
                g.limit.unwrap_or(f64::INFINITY),
                mean_std(
                    &rep.runs_of(g)
                        .map(|r| r.eval.power_gain)
                        .collect::<Vec<_>>(),
                )
                .0,
            )
        })
        .collect();
    let mut sorted = ordered.clone();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let monotone = sorted.windows(2).all(|w| w[1].1 >= w[0].1);
    let _ = writeln!(
        md,
        "2. *Relaxed constraints give more power*: {} (mean gain by Delta_max: {}).",
        if monotone {
            "**agrees**"
        } else {
            "**does not agree**"
        },
        sorted
            .iter()
            .map(|(l, g)| format!(
                "{}: {:+.2} %",
                if l.is_finite() {
                    format!("{l}")
                } else {
                    "none".into()
                },
                100.0 * g
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let scaled_30k = 30_000.0 * rep.study.scale;
    let mut active = Vec::new();
    for g in rep.groups.iter().filter(|g| g.limit.is_some()) {
        // The last bin where the seeds' mean penalty is below -0.01 per step.
        let per: Vec<Vec<Option<f64>>> = rep
            .runs_of(g)
            .map(|r| {
                let c: Vec<(f64, f64)> = r.curve.iter().map(|x| (x.0, x.2)).collect();
                binned(&c, total_steps, bins)
            })
            .collect();
        let last_active = (0..bins)
            .filter(|&b| {
                let v: Vec<f64> = per.iter().filter_map(|s| s[b]).collect();
                !v.is_empty() && v.iter().sum::<f64>() / (v.len() as f64) < -0.01
            })
            .max()
            .map(|b| (b as f64 + 1.0) * total_steps / bins as f64);
        active.push((g.label.clone(), g.limit.unwrap_or(0.0), last_active));
    }
    let penalty_ok = active
        .iter()
        .all(|(_, l, last)| *l <= 10.0 || last.is_none_or(|s| s <= 1.5 * scaled_30k));
    let _ =
        writeln!(
        md,
        "3. *The penalty stops being active after about 30,000 steps except at 10 %*: {} (last \
         step range where the seeds' mean r_penalty is below -0.01: {}; 30,000 steps at this \
         scale are {:.0}).",
        if penalty_ok { "**agrees**" } else { "**does not agree**" },
        active
            .iter()
            .map(|(l, _, s)| format!(
                "{l} pp: {}",
                s.map_or("never".into(), |s| format!("{s:.0}"))
            ))
            .collect::<Vec<_>>()
            .join(", "),
        scaled_30k
    );
    let respected: Vec<String> = rep
        .groups
        .iter()
        .filter(|g| g.limit.is_some_and(|l| l >= 20.0))
        .map(|g| {
            let l = g.limit.unwrap_or(0.0);
            let (rf, su) = (
                rep.rep(g).eval.rainflow.delta_pct_mean,
                rep.rep(g).eval.surrogate.delta_pct_mean,
            );
            format!(
                "{} pp: rainflow {rf:+.1} pp ({}), surrogate {su:+.1} pp ({})",
                g.label,
                if rf <= l { "respected" } else { "exceeded" },
                if su <= l { "respected" } else { "exceeded" }
            )
        })
        .collect();
    let resp_ok = rep
        .groups
        .iter()
        .filter(|g| g.limit.is_some_and(|l| l >= 20.0))
        .all(|g| rep.rep(g).eval.rainflow.delta_pct_mean <= g.limit.unwrap_or(0.0));
    let _ = writeln!(
        md,
        "4. *20 % and 30 % respected on the unseen box* (representative's mean Delta): {} ({}).",
        if respected.is_empty() {
            "not tested (no such Delta_max in this study)"
        } else if resp_ok {
            "**agrees** on the load model"
        } else {
            "**does not agree** on the load model"
        },
        respected.join("; ")
    );
    if let Some(g) = rep.groups.iter().find(|g| g.limit.is_none()) {
        let d = &rep.rep(g).eval.rainflow.del_change;
        let front_down = d.first().is_some_and(|&x| x < 0.0);
        let down_up = d.iter().skip(1).any(|&x| x > 0.0);
        let _ = writeln!(
            md,
            "5. *Front-turbine DEL down, downstream DEL up when unconstrained* (rainflow, \
             representative): {} (DEL change per turbine {}).",
            if front_down && down_up {
                "**agrees**"
            } else {
                "**does not agree**"
            },
            d.iter()
                .map(|x| format!("{:+.1} %", 100.0 * x))
                .collect::<Vec<_>>()
                .join(" / ")
        );
    }
    if let Some(b) = best_free {
        let _ = writeln!(
            md,
            "\nBeyond the paper: the best static setting gains {:+.2} % at {:+.0} / {:+.0} deg; \
             the learned unconstrained representative reaches {}.",
            100.0 * b.power_gain,
            b.yaw0_deg,
            b.yaw1_deg,
            rep.groups.iter().find(|g| g.limit.is_none()).map_or(
                "- (no unconstrained run)".into(),
                |g| format!(
                    "{:.0} % of it",
                    100.0 * rep.rep(g).eval.power_gain / b.power_gain.max(1e-9)
                )
            )
        );
    }
}
