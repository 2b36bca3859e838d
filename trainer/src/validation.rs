//! Which snapshot a run exports when `[validation]` is on: each candidate policy evaluated on
//! held-out validation boxes with the study's protocol, the best feasible one kept.
//!
//! Why: a Lagrangian run's policy cycles with its multiplier, and both the multiplier and
//! `lagrangian.export = "best_probe"` judge the load limit on training boxes, by the
//! training estimator, over a few episodes. The best of those episodes is partly the luckiest
//! box (the same selection that makes the best static yaw on one box unreachable elsewhere:
//! `reports/pilots/README.md`), and the exported policies broke the limit on the study's box
//! on most seeds (`reports/paper-lagrangian-blind-yaw`). Here every candidate runs through
//! `runtime-nostd` on the same validation boxes from the developed flow at zero yaw, Delta by
//! the sliding-window rainflow DEL, exactly as `trainer eval` scores the study's box, which
//! stays unseen.
//!
//! Candidates: a snapshot every `validation.snapshot_every` environment steps once learning
//! has started (`candidates/step-<N>.bin`, written at the same steps when a run resumes), the
//! policy at the run's end and, with `lagrangian.export = "best_probe"`, the best probe
//! episode's. Rule ([`choose`]): among the candidates within Delta_max - `delta_margin_pp`
//! over at least `within_min` of the analysis region on every validation box (and, with
//! `yaw_caps`, every turbine within the owner's 90 deg/h and 12 reversals/h there), the
//! highest mean power gain; if none is, the one closest to feasible. Written: `validation.csv` (one row per candidate and box), `validation.md`, and
//! every evaluation's folder under `validation/`.

use crate::config::{Config, DeltaMax};
use crate::error::{IoAt, Result};
use crate::eval;
use std::path::{Path, PathBuf};
use wakesteer_plot::progress::bar;
use wakesteer_sim::parallel::map_in_order;

/// One candidate on one validation box.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoxScore {
    /// The validation box's seed.
    pub box_seed: u64,
    /// Mean farm power gain over the greedy baseline in the analysis region (fraction).
    pub power_gain: f64,
    /// Mean rainflow Delta, pp.
    pub delta_rainflow_pct: f64,
    /// Fraction of the analysis region with rainflow Delta within the validation limit.
    pub within_rainflow: f64,
    /// Mean surrogate Delta, pp.
    pub delta_surrogate_pct: f64,
    /// The busiest turbine's yaw travel, deg/h.
    pub yaw_travel_max_deg_per_h: f64,
    /// The busiest turbine's direction reversals, 1/h.
    pub yaw_reversals_max_per_h: f64,
}

/// One candidate policy and its scores, one per validation box.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// `step-<N>`, `last` or `best_probe`.
    pub name: String,
    /// The blob.
    pub path: PathBuf,
    /// Per validation box, in seed order.
    pub scores: Vec<BoxScore>,
}

impl Candidate {
    /// Mean power gain over the validation boxes.
    pub fn mean_gain(&self) -> f64 {
        self.scores.iter().map(|s| s.power_gain).sum::<f64>() / self.scores.len().max(1) as f64
    }

    /// The worst box's fraction within the limit.
    pub fn min_within(&self) -> f64 {
        self.scores
            .iter()
            .map(|s| s.within_rainflow)
            .fold(f64::INFINITY, f64::min)
    }

    /// Within the limit over at least `rule.within_min` of the region on every box.
    pub fn feasible(&self, rule: &Rule) -> bool {
        !self.scores.is_empty() && self.min_within() >= rule.within_min
    }

    /// Within the load limit and, when the rule has them, the yaw caps: what the first tier
    /// of [`choose`] keeps.
    pub fn acceptable(&self, rule: &Rule) -> bool {
        self.feasible(rule) && self.yaw_within_caps(rule)
    }

    /// Every turbine within the owner's yaw caps on every box (true when the rule has none).
    pub fn yaw_within_caps(&self, rule: &Rule) -> bool {
        rule.yaw_caps.is_none_or(|(travel, reversals)| {
            self.scores.iter().all(|s| {
                s.yaw_travel_max_deg_per_h <= travel && s.yaw_reversals_max_per_h <= reversals
            })
        })
    }
}

/// What makes a candidate acceptable (`[validation]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule {
    /// The least fraction of the analysis region within the limit, on every box.
    pub within_min: f64,
    /// With `validation.yaw_caps`: the busiest turbine's travel (deg/h) and reversals (1/h)
    /// at most these on every box.
    pub yaw_caps: Option<(f64, f64)>,
}

impl Rule {
    /// The rule of a config.
    pub fn of(cfg: &Config) -> Self {
        let v = &cfg.validation;
        Rule {
            within_min: v.within_min,
            yaw_caps: v.yaw_caps.then_some((
                eval::activity::MAX_TRAVEL_DEG_PER_H,
                eval::activity::MAX_REVERSALS_PER_H,
            )),
        }
    }
}

/// The chosen candidate's index, in tiers: among those within the load limit and the yaw
/// caps, the highest mean gain; else among those within the load limit; else the one with
/// the highest worst-box fraction within (then the higher gain). Ties keep the earlier
/// candidate. None without candidates.
pub fn choose(candidates: &[Candidate], rule: &Rule) -> Option<usize> {
    let all: Vec<usize> = (0..candidates.len()).collect();
    let load: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&i| candidates[i].feasible(rule))
        .collect();
    let both: Vec<usize> = load
        .iter()
        .copied()
        .filter(|&i| candidates[i].acceptable(rule))
        .collect();
    let by_gain = |pool: &[usize]| -> Option<usize> {
        let mut best = *pool.first()?;
        for &i in &pool[1..] {
            if candidates[i].mean_gain() > candidates[best].mean_gain() {
                best = i;
            }
        }
        Some(best)
    };
    by_gain(&both).or_else(|| by_gain(&load)).or_else(|| {
        let key = |i: usize| (candidates[i].min_within(), candidates[i].mean_gain());
        let mut best = *all.first()?;
        for &i in &all[1..] {
            if key(i) > key(best) {
                best = i;
            }
        }
        Some(best)
    })
}

/// A snapshot is due after the vector step that took the run from `before` to `after`
/// environment steps: it crossed a multiple of `snapshot_every` at or after learning starts.
pub fn snapshot_due(cfg: &Config, before: usize, after: usize) -> bool {
    let v = &cfg.validation;
    v.enabled()
        && after >= cfg.sac.learning_starts
        && after / v.snapshot_every.max(1) > before / v.snapshot_every.max(1)
}

/// Where the snapshot at environment step `step` goes.
pub fn snapshot_path(out: &Path, step: usize) -> PathBuf {
    out.join("candidates").join(format!("step-{step:07}.bin"))
}

/// The candidates in `out`: the snapshots in step order, then `last` (the policy at the end,
/// `last_blob`) and `best_probe` (the best probe episode's blob, when the run has one).
pub fn candidates(
    out: &Path,
    last_blob: &Path,
    best_probe: Option<&Path>,
) -> Result<Vec<Candidate>> {
    let dir = out.join("candidates");
    let mut snaps: Vec<(String, PathBuf)> = Vec::new();
    if dir.exists() {
        for entry in std::fs::read_dir(&dir).at(&dir)? {
            let p = entry.at(&dir)?.path();
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            if stem.starts_with("step-") && p.extension().is_some_and(|x| x == "bin") {
                snaps.push((stem.to_string(), p.clone()));
            }
        }
    }
    snaps.sort();
    snaps.push(("last".into(), last_blob.to_path_buf()));
    if let Some(best) = best_probe {
        snaps.push(("best_probe".into(), best.to_path_buf()));
    }
    Ok(snaps
        .into_iter()
        .map(|(name, path)| Candidate {
            name,
            path,
            scores: Vec::new(),
        })
        .collect())
}

/// Evaluate every candidate on every validation box (on `cfg.train.threads` workers; the
/// scores do not depend on the split), write `validation.csv` and `validation.md`, and
/// return the candidates with their scores and the chosen one's index.
pub fn validate(
    cfg: &Config,
    out: &Path,
    mut cands: Vec<Candidate>,
) -> Result<(Vec<Candidate>, usize)> {
    let v = &cfg.validation;
    let seeds = v.box_seeds();
    // Evaluated against the tighter limit when a margin is asked for.
    let mut eval_cfg = cfg.clone();
    if let DeltaMax::Pct(d) = cfg.env.delta_max {
        eval_cfg.env.delta_max = DeltaMax::Pct((d - v.delta_margin_pp).max(0.0));
    }
    let boxes = seeds
        .iter()
        .map(|&s| crate::train::pool_box(cfg, s))
        .collect::<Result<Vec<_>, _>>()?;
    let jobs: Vec<(usize, usize)> = (0..cands.len())
        .flat_map(|c| (0..seeds.len()).map(move |b| (c, b)))
        .collect();
    let pb = bar(jobs.len() as u64, "validation (candidate x box)");
    let workers = cfg.train.threads.clamp(1, jobs.len().max(1));
    let scores = map_in_order(&jobs, workers, |&(c, b)| -> Result<BoxScore> {
        let dir = out
            .join("validation")
            .join(&cands[c].name)
            .join(format!("box{}", seeds[b]));
        let s = eval::evaluate(
            &eval_cfg,
            &cands[c].path,
            boxes[b].clone(),
            v.duration_s,
            v.analysis_from_s,
            &dir,
        );
        pb.inc(1);
        let s = s?;
        let busiest =
            |f: fn(&eval::TurbineActivity) -> f64| s.yaw.turbines.iter().map(f).fold(0.0, f64::max);
        Ok(BoxScore {
            box_seed: seeds[b],
            power_gain: s.power_gain,
            delta_rainflow_pct: s.rainflow.delta_pct_mean,
            within_rainflow: s.rainflow.within_limit,
            delta_surrogate_pct: s.surrogate.delta_pct_mean,
            yaw_travel_max_deg_per_h: busiest(|t| t.agents.travel_deg_per_h),
            yaw_reversals_max_per_h: busiest(|t| t.agents.reversals_per_h),
        })
    });
    pb.finish_and_clear();
    for (&(c, _), score) in jobs.iter().zip(scores) {
        cands[c].scores.push(score?);
    }
    let chosen = choose(&cands, &Rule::of(cfg)).unwrap_or(0);
    write_tables(cfg, out, &cands, chosen)?;
    Ok((cands, chosen))
}

/// `validation.csv` and `validation.md`.
fn write_tables(cfg: &Config, out: &Path, cands: &[Candidate], chosen: usize) -> Result<()> {
    let v = &cfg.validation;
    let rule = Rule::of(cfg);
    let mut csv = String::from(
        "candidate,box_seed,power_gain,delta_rainflow_pct,within_rainflow,delta_surrogate_pct,yaw_travel_max_deg_per_h,yaw_reversals_max_per_h,chosen\n",
    );
    for (i, c) in cands.iter().enumerate() {
        for s in &c.scores {
            csv.push_str(&format!(
                "{},{},{:.6},{:.3},{:.4},{:.3},{:.1},{:.2},{}\n",
                c.name,
                s.box_seed,
                s.power_gain,
                s.delta_rainflow_pct,
                s.within_rainflow,
                s.delta_surrogate_pct,
                s.yaw_travel_max_deg_per_h,
                s.yaw_reversals_max_per_h,
                i == chosen
            ));
        }
    }
    let p = out.join("validation.csv");
    std::fs::write(&p, csv).at(&p)?;
    let limit = match cfg.env.delta_max.pct() {
        Some(d) => format!("{:.1} pp", (d - v.delta_margin_pp).max(0.0)),
        None => "no limit".into(),
    };
    let mut md = format!(
        "# Validation\n\nEach candidate through `runtime-nostd` on validation boxes {:?} ({} s, analysis from {} s, rainflow Delta). Feasible: within {limit} over at least {:.0} % of the analysis region on every box. Exported: **{}**.\n\n| candidate | mean gain | worst box within | mean rainflow Delta | feasible |\n|---|---|---|---|---|\n",
        v.box_seeds(),
        v.duration_s,
        v.analysis_from_s,
        100.0 * v.within_min,
        cands.get(chosen).map_or("-", |c| c.name.as_str()),
    );
    for c in cands {
        let delta = c.scores.iter().map(|s| s.delta_rainflow_pct).sum::<f64>()
            / c.scores.len().max(1) as f64;
        md.push_str(&format!(
            "| {} | {:+.2} % | {:.0} % | {:+.1} pp | {} |\n",
            c.name,
            100.0 * c.mean_gain(),
            100.0 * c.min_within(),
            delta,
            if c.acceptable(&rule) { "yes" } else { "no" }
        ));
    }
    let p = out.join("validation.md");
    std::fs::write(&p, md).at(&p)
}

/// What a finished run's validation chose, read back from its `validation.csv` (for the
/// study's report).
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The exported candidate's name.
    pub exported: String,
    /// Its mean power gain over the validation boxes.
    pub mean_gain: f64,
    /// Its worst box's fraction within the limit.
    pub min_within: f64,
    /// Candidates that were feasible, of all candidates.
    pub feasible: usize,
    /// All candidates.
    pub candidates: usize,
    /// Validation boxes.
    pub boxes: usize,
}

/// Read `<run>/validation.csv` (None when the run was not validated), judging feasibility by
/// `rule`.
pub fn read_outcome(run: &Path, rule: &Rule) -> Result<Option<Outcome>> {
    let p = run.join("validation.csv");
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).at(&p)?;
    // Each candidate with its scores, and whether it was the one chosen.
    let mut cands: Vec<(Candidate, bool)> = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || crate::error::malformed(&p, format!("line {}: {line}", k + 1));
        if f.len() < 9 {
            return Err(bad());
        }
        let num = |i: usize| f[i].parse::<f64>().map_err(|_| bad());
        let score = BoxScore {
            box_seed: f[1].parse().map_err(|_| bad())?,
            power_gain: num(2)?,
            delta_rainflow_pct: num(3)?,
            within_rainflow: num(4)?,
            delta_surrogate_pct: num(5)?,
            yaw_travel_max_deg_per_h: num(6)?,
            yaw_reversals_max_per_h: num(7)?,
        };
        match cands.iter_mut().find(|c| c.0.name == f[0]) {
            Some(c) => c.0.scores.push(score),
            None => cands.push((
                Candidate {
                    name: f[0].to_string(),
                    path: PathBuf::new(),
                    scores: vec![score],
                },
                f[8] == "true",
            )),
        }
    }
    let Some((chosen, _)) = cands.iter().find(|c| c.1) else {
        return Err(crate::error::malformed(&p, "no candidate marked chosen"));
    };
    Ok(Some(Outcome {
        exported: chosen.name.clone(),
        mean_gain: chosen.mean_gain(),
        min_within: chosen.min_within(),
        feasible: cands.iter().filter(|c| c.0.acceptable(rule)).count(),
        candidates: cands.len(),
        boxes: chosen.scores.len(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cand(name: &str, scores: &[(f64, f64)]) -> Candidate {
        Candidate {
            name: name.into(),
            path: PathBuf::new(),
            scores: scores
                .iter()
                .map(|&(power_gain, within_rainflow)| BoxScore {
                    power_gain,
                    within_rainflow,
                    ..BoxScore::default()
                })
                .collect(),
        }
    }

    fn rule(within_min: f64) -> Rule {
        Rule {
            within_min,
            yaw_caps: None,
        }
    }

    #[test]
    fn with_yaw_caps_a_quiet_feasible_candidate_wins_over_a_busier_one() {
        let mut c = [
            cand("busy", &[(0.10, 1.0), (0.09, 1.0)]),
            cand("quiet", &[(0.06, 1.0), (0.05, 0.99)]),
            cand("over", &[(0.30, 0.5), (0.30, 0.5)]),
        ];
        for s in &mut c[0].scores {
            s.yaw_travel_max_deg_per_h = 120.0;
            s.yaw_reversals_max_per_h = 8.0;
        }
        c[1].scores[1].yaw_reversals_max_per_h = 12.0;
        let caps = Rule {
            within_min: 0.95,
            yaw_caps: Some((90.0, 12.0)),
        };
        assert_eq!(
            choose(&c, &rule(0.95)),
            Some(0),
            "no caps: the gain decides"
        );
        assert_eq!(choose(&c, &caps), Some(1));
        // No quiet one: the load limit still decides before the gain.
        c[1].scores[0].yaw_reversals_max_per_h = 13.0;
        assert_eq!(choose(&c, &caps), Some(0));
    }

    #[test]
    fn the_best_feasible_candidate_wins_over_a_better_infeasible_one() {
        let c = [
            cand("a", &[(0.05, 1.0), (0.04, 0.97)]),
            cand("b", &[(0.30, 1.0), (0.25, 0.60)]),
            cand("c", &[(0.08, 0.96), (0.07, 1.0)]),
            cand("d", &[(0.02, 1.0), (0.02, 1.0)]),
        ];
        assert_eq!(choose(&c, &rule(0.95)), Some(2));
        // A stricter rule leaves only a and d, and a gains more.
        assert_eq!(choose(&c, &rule(0.97)), Some(0));
    }

    #[test]
    fn without_a_feasible_candidate_the_closest_to_feasible_wins() {
        let c = [
            cand("a", &[(0.30, 0.2), (0.25, 0.9)]),
            cand("b", &[(0.05, 0.8), (0.04, 0.9)]),
            cand("c", &[(0.06, 0.8), (0.01, 1.0)]),
        ];
        // b and c are both 80 % within on their worst box; b gains 4.5 %, c 3.5 %.
        assert_eq!(choose(&c, &rule(0.95)), Some(1));
        assert_eq!(choose(&[], &rule(0.95)), None);
    }

    #[test]
    fn snapshots_fall_on_multiples_of_the_interval_once_learning_started() {
        let mut cfg = Config::default();
        cfg.validation.boxes = 2;
        cfg.validation.snapshot_every = 100;
        cfg.sac.learning_starts = 250;
        let due: Vec<usize> = (1..=40)
            .map(|k| k * 15)
            .filter(|&after| snapshot_due(&cfg, after - 15, after))
            .collect();
        assert_eq!(due, vec![300, 405, 510, 600]);
        cfg.validation.boxes = 0;
        assert!(
            !snapshot_due(&cfg, 285, 300),
            "off without validation boxes"
        );
    }
}
