//! The representatives on further unseen boxes: each Delta_max's representative blob
//! evaluated, with the study's protocol, on [`OTHER_BOXES`] more boxes of the same condition
//! (box seeds after the study's evaluation box), as a user deploying it would see it.
//!
//! Why: a policy tuned to one box's loads can look safe there and exceed its limit on the
//! next (the paper-reward study's Delta_max 10 and 20 policies kept within their limit over
//! 59 % and 89 % of other boxes while reading 97-100 % on the study's). The study's numbers
//! stay on its own box; this table says how far they carry.
//!
//! Files: `<run>/eval-box<seed>/` of each representative (what `trainer eval --run <run>
//! --box-seed <seed>` writes), computed once and then read.

use super::plan::read_toml;
use super::results::Report;
use crate::config::Config;
use crate::error::{IoAt, Result};
use crate::{eval, train};
use std::fmt::Write as _;
use std::path::Path;

/// Further unseen boxes each representative is evaluated on.
pub const OTHER_BOXES: u64 = 2;

/// The further boxes' seeds: the ones right after the study's evaluation box.
pub fn other_box_seeds(eval_box_seed: u64) -> Vec<u64> {
    (1..=OTHER_BOXES).map(|k| eval_box_seed + k).collect()
}

/// Evaluate every Delta_max's representative on the further boxes where that evaluation is
/// not in its run folder yet (`compute` false: only report what is there). Returns the
/// evaluations made.
pub fn evaluate_representatives(out: &Path, compute: bool) -> Result<usize> {
    let rep = Report::load(out, &[])?;
    let mut made = 0;
    if !compute {
        return Ok(made);
    }
    for g in &rep.groups {
        let r = rep.rep(g);
        let dir = rep.run_dir(r);
        // The run's own config, as `trainer eval --run` reads it.
        let (cfg, _) = Config::load(&dir.join("config.toml"))?;
        for seed in other_box_seeds(rep.study.eval_box_seed) {
            let ed = dir.join(eval::eval_dir_name(None, seed));
            if ed.join("summary.toml").exists() {
                continue;
            }
            evaluate_on(
                &rep,
                &cfg,
                &dir.join("policy.bin"),
                Path::new(&r.spec.name),
                seed,
                &ed,
            )?;
            made += 1;
        }
    }
    Ok(made)
}

/// Evaluate `policy` with the study's protocol on the unseen box `seed` into `ed` (what
/// `trainer eval` writes, `summary.md` naming the run `name`).
pub(crate) fn evaluate_on(
    rep: &Report,
    cfg: &Config,
    policy: &Path,
    name: &Path,
    seed: u64,
    ed: &Path,
) -> Result<()> {
    eval::check_unseen_box(cfg, seed)?;
    let (duration, from) = (rep.study.duration_s, rep.study.analysis_from_s);
    let s = eval::evaluate(cfg, policy, train::pool_box(cfg, seed)?, duration, from, ed)?;
    let md = s.markdown(name, Some(seed), duration, from, cfg);
    std::fs::write(ed.join("summary.md"), md).at(&ed.join("summary.md"))
}

/// The report's section: one row per representative and box (the study's box first).
pub fn section(rep: &Report, md: &mut String) {
    let seeds = other_box_seeds(rep.study.eval_box_seed);
    let mut rows = String::new();
    let mut found = 0;
    for g in &rep.groups {
        let r = rep.rep(g);
        let dir = rep.run_dir(r);
        let mut evals = vec![(rep.study.eval_box_seed, Some(r.eval.clone()))];
        for &s in &seeds {
            let p = dir.join(eval::eval_dir_name(None, s)).join("summary.toml");
            evals.push((s, read_toml::<eval::EvalSummary>(&p).ok()));
        }
        for (seed, e) in evals {
            let Some(e) = e else {
                let _ = writeln!(
                    rows,
                    "| {} | {} | {seed} | not evaluated | | | | |",
                    g.label, r.spec.name
                );
                continue;
            };
            if seed != rep.study.eval_box_seed {
                found += 1;
            }
            let worst = |f: fn(&eval::YawActivity) -> f64| {
                e.yaw
                    .turbines
                    .iter()
                    .map(|t| f(&t.agents))
                    .fold(f64::NAN, f64::max)
            };
            let within = match g.limit {
                Some(_) => format!("{:.0} %", 100.0 * e.rainflow.within_limit),
                None => "-".into(),
            };
            let _ =
                writeln!(
                rows,
                "| {} | {} | {seed}{} | {:+.2} % | {:+.1} pp | {within} | {:.0} deg/h | {:.1} /h |",
                g.label,
                r.spec.name,
                if seed == rep.study.eval_box_seed { " (the study's)" } else { "" },
                100.0 * e.power_gain,
                e.rainflow.delta_pct_mean,
                worst(|a| a.travel_deg_per_h),
                worst(|a| a.reversals_per_h),
            );
        }
    }
    if rep.groups.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "## The representatives on other unseen boxes\n\n\
         Each Delta_max's representative blob (`policies/dmax-<Delta_max>.bin`) evaluated with \
         the same protocol on {} further boxes of the same condition (box seeds {}; `trainer \
         eval --run runs/<run> --box-seed <seed>` gives the same), next to the study's box: \
         how far the study's numbers carry. Delta and within from the rainflow estimator; yaw \
         the busiest turbine's.{}\n\n\
         | Delta_max | representative | box seed | power gain | Delta rainflow | within Delta_max | yaw travel | yaw reversals |\n\
         |---|---|---|---|---|---|---|---|\n{rows}",
        OTHER_BOXES,
        seeds
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        if found == 0 {
            " (Not evaluated yet: the full study evaluates them after its last run.)"
        } else {
            ""
        }
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_other_boxes_follow_the_study_box() {
        assert_eq!(other_box_seeds(1000), vec![1001, 1002]);
    }
}
