//! The study's report as a value: every finished run's evaluation summary (power, DELs, yaw
//! activity per turbine) and training metrics (r_power, r_penalty, and the Lagrange
//! multiplier's trajectory when the run has one), grouped by Delta_max with each group's
//! representative. [`super::render`] and [`super::figures`] draw it; nothing here writes.

use super::orchestrate::{run_finished, Trained};
use super::plan::{delta_label, read_toml, RunSpec, Study};
use crate::error::{malformed, IoAt, Result};
use crate::eval;
use crate::static_yaw::StaticPoint;
use std::path::{Path, PathBuf};

/// The Lagrange multiplier's trajectory of one run: `metrics.csv`'s `lambda`, `cost` (the
/// pooled measured constraint cost) and `cost_q` (the critics' cost estimate) against the
/// environment step, rows where lambda is not a number left out; `cost` / `cost_q` NaN where
/// the file lacks them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LambdaTrace {
    /// Cumulative environment step.
    pub step: Vec<f64>,
    /// The multiplier.
    pub lambda: Vec<f64>,
    /// Measured constraint cost.
    pub cost: Vec<f64>,
    /// The critics' cost estimate.
    pub cost_q: Vec<f64>,
}

impl LambdaTrace {
    /// The multiplier at the end of training.
    pub fn final_lambda(&self) -> f64 {
        self.lambda.last().copied().unwrap_or(f64::NAN)
    }

    /// Mean of the finite values of `v` over the last 10 % of the rows (NaN if none).
    pub fn tail_mean(v: &[f64]) -> f64 {
        let tail = &v[v.len() - (v.len() / 10).max(1).min(v.len())..];
        let f: Vec<f64> = tail.iter().copied().filter(|x| x.is_finite()).collect();
        if f.is_empty() {
            f64::NAN
        } else {
            f.iter().sum::<f64>() / f.len() as f64
        }
    }
}

/// One finished run's results, as the report uses them.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The run.
    pub spec: RunSpec,
    /// Its evaluation (`eval-box<seed>/summary.toml`; yaw activity in `eval.yaw`).
    pub eval: eval::EvalSummary,
    /// Training wall time, s.
    pub wall_s: f64,
    /// Mean r_power over the last 10 % of training.
    pub final_r_power: f64,
    /// Training curve: (environment step, r_power, r_penalty) per vector step.
    pub curve: Vec<(f64, f64, f64)>,
    /// The Lagrange multiplier's trajectory (None: `metrics.csv` has no `lambda`, a penalty
    /// run).
    pub lambda: Option<LambdaTrace>,
    /// What `[validation]` exported (None: the run was not validated).
    pub validation: Option<crate::validation::Outcome>,
}

/// A CSV file as (header, rows of numbers; non-numbers and empty cells become NaN).
pub(crate) fn read_numeric_csv(p: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(p).at(p)?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| malformed(p, "empty"))?
        .split(',')
        .map(|h| h.trim().to_string())
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok((header, rows))
}

pub(crate) fn col(header: &[String], name: &str, file: &Path) -> Result<usize> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| malformed(file, format!("no column {name}")))
}

fn cell(row: &[f64], c: Option<usize>) -> f64 {
    c.and_then(|c| row.get(c).copied()).unwrap_or(f64::NAN)
}

/// The evaluation time series the report draws: (t, agents' farm power, baseline farm power,
/// yaw per turbine), kW and deg.
pub(crate) type EvalSeries = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Vec<f64>>);

pub(crate) fn eval_series(eval_dir: &Path, n: usize) -> Result<EvalSeries> {
    let p = eval_dir.join("timeseries.csv");
    let (h, rows) = read_numeric_csv(&p)?;
    let ct = col(&h, "t_s", &p)?;
    let cols = |c: &str| -> Result<Vec<usize>> {
        (0..n).map(|i| col(&h, &format!("{c}_{i}"), &p)).collect()
    };
    let (pa, pb, cy) = (
        cols("power_agent_kw")?,
        cols("power_baseline_kw")?,
        cols("yaw_deg")?,
    );
    let sum = |cs: &[usize]| -> Vec<f64> {
        rows.iter()
            .map(|r| cs.iter().map(|&c| cell(r, Some(c))).sum())
            .collect()
    };
    Ok((
        rows.iter().map(|r| cell(r, Some(ct))).collect(),
        sum(&pa),
        sum(&pb),
        cy.iter()
            .map(|&c| rows.iter().map(|r| cell(r, Some(c))).collect())
            .collect(),
    ))
}

/// A run's training metrics: the curve (step, r_power, r_penalty) and the multiplier's
/// trajectory (None without a `lambda` column).
pub type Metrics = (Vec<(f64, f64, f64)>, Option<LambdaTrace>);

/// A run's `metrics.csv`: the training curve (step, r_power, r_penalty) and, when the file
/// has a `lambda` column, the multiplier's trajectory.
pub fn read_metrics(run_dir: &Path) -> Result<Metrics> {
    let p = run_dir.join("metrics.csv");
    let (h, rows) = read_numeric_csv(&p)?;
    let (cs, cp, cq) = (
        col(&h, "step", &p)?,
        col(&h, "r_power", &p)?,
        col(&h, "r_penalty", &p)?,
    );
    let curve = rows
        .iter()
        .map(|r| (cell(r, Some(cs)), cell(r, Some(cp)), cell(r, Some(cq))))
        .collect();
    let opt = |name: &str| h.iter().position(|x| x == name);
    let lambda = opt("lambda").map(|cl| {
        let (cc, ccq) = (opt("cost"), opt("cost_q"));
        let mut t = LambdaTrace::default();
        for r in rows.iter().filter(|r| cell(r, Some(cl)).is_finite()) {
            t.step.push(cell(r, Some(cs)));
            t.lambda.push(cell(r, Some(cl)));
            t.cost.push(cell(r, cc));
            t.cost_q.push(cell(r, ccq));
        }
        t
    });
    Ok((curve, lambda))
}

/// Bin a curve into `bins` equal step ranges up to `max_step`: per bin the mean.
pub(crate) fn binned(curve: &[(f64, f64)], max_step: f64, bins: usize) -> Vec<Option<f64>> {
    let mut sum = vec![0.0; bins];
    let mut cnt = vec![0usize; bins];
    for &(s, v) in curve {
        if !v.is_finite() {
            continue;
        }
        let b = ((s / max_step * bins as f64) as usize).min(bins - 1);
        sum[b] += v;
        cnt[b] += 1;
    }
    (0..bins)
        .map(|b| (cnt[b] > 0).then(|| sum[b] / cnt[b] as f64))
        .collect()
}

pub(crate) fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

/// Read one finished run folder's results (`dir` holds `metrics.csv` and, in a study,
/// `trained.toml`: without it the wall time is NaN; `eval_dir` holds the evaluation's
/// `summary.toml`).
pub fn read_run(spec: RunSpec, dir: &Path, eval_dir: &Path) -> Result<RunResult> {
    let summary: eval::EvalSummary = read_toml(&eval_dir.join("summary.toml"))?;
    let trained = dir.join("trained.toml");
    let wall_s = if trained.exists() {
        read_toml::<Trained>(&trained)?.wall_s
    } else {
        f64::NAN
    };
    let (curve, lambda) = read_metrics(dir)?;
    let rule = match dir.join("config.toml") {
        p if p.exists() => crate::validation::Rule::of(&crate::config::Config::load(&p)?.0),
        _ => crate::validation::Rule::of(&crate::config::Config::default()),
    };
    let validation = crate::validation::read_outcome(dir, &rule)?;
    let tail = &curve[curve.len() - (curve.len() / 10).max(1).min(curve.len())..];
    let final_r_power = tail.iter().map(|c| c.1).sum::<f64>() / tail.len().max(1) as f64;
    Ok(RunResult {
        spec,
        eval: summary,
        wall_s,
        final_r_power,
        curve,
        lambda,
        validation,
    })
}

/// Gather every finished run of the study in `out` (finished here or copied from elsewhere).
pub fn gather(out: &Path) -> Result<(Study, Vec<RunResult>)> {
    let study = Study::load(out)?;
    let mut results = Vec::new();
    for spec in study.runs() {
        if !run_finished(&study, out, &spec) {
            continue;
        }
        let dir = out.join("runs").join(&spec.name);
        let ed = study.eval_dir(&dir);
        results.push(read_run(spec, &dir, &ed)?);
    }
    Ok((study, results))
}

/// The representative run of one Delta_max: the seed whose final training r_power is the
/// median of the seeds' (the lower median for an even count), as the paper shows "a single
/// set of representative agents".
pub fn representative<'a>(runs: &[&'a RunResult]) -> Option<&'a RunResult> {
    let mut v: Vec<&RunResult> = runs.to_vec();
    v.sort_by(|a, b| {
        a.final_r_power
            .total_cmp(&b.final_r_power)
            .then(a.spec.seed.cmp(&b.spec.seed))
    });
    v.get((v.len().max(1) - 1) / 2).copied()
}

/// The runs of one Delta_max (indices into [`Report::results`]) and its representative.
#[derive(Clone, Debug)]
pub struct Group {
    /// "20" or "none".
    pub label: String,
    /// The limit, pp (None: unconstrained).
    pub limit: Option<f64>,
    /// Its finished runs, seed order.
    pub runs: Vec<usize>,
    /// Its representative.
    pub rep: usize,
}

/// The whole report's content.
#[derive(Clone, Debug)]
pub struct Report {
    /// The study folder.
    pub out: PathBuf,
    /// The plan.
    pub study: Study,
    /// Every finished run.
    pub results: Vec<RunResult>,
    /// Per Delta_max of the plan with a finished run, in the plan's order.
    pub groups: Vec<Group>,
    /// The static-yaw reference points (empty: skipped).
    pub static_pts: Vec<StaticPoint>,
    /// Environment steps of one run at the study's scale.
    pub total_steps: f64,
}

impl Report {
    /// Read the study in `out` and its finished runs.
    pub fn load(out: &Path, static_pts: &[StaticPoint]) -> Result<Self> {
        let (study, results) = gather(out)?;
        let groups = study
            .delta_max
            .iter()
            .filter_map(|d| {
                let runs: Vec<usize> = (0..results.len())
                    .filter(|&i| results[i].spec.delta_max == *d)
                    .collect();
                let refs: Vec<&RunResult> = runs.iter().map(|&i| &results[i]).collect();
                let rep = representative(&refs)?;
                let rep = runs
                    .iter()
                    .copied()
                    .find(|&i| results[i].spec.name == rep.spec.name)?;
                Some(Group {
                    label: delta_label(d),
                    limit: d.pct(),
                    runs,
                    rep,
                })
            })
            .collect();
        let total_steps = study.run_config(&study.runs()[0], 1)?.train.total_steps as f64;
        Ok(Report {
            out: out.to_path_buf(),
            study,
            results,
            groups,
            static_pts: static_pts.to_vec(),
            total_steps,
        })
    }

    /// The runs of a group.
    pub fn runs_of<'a>(&'a self, g: &'a Group) -> impl Iterator<Item = &'a RunResult> + 'a {
        g.runs.iter().map(move |&i| &self.results[i])
    }

    /// A group's representative.
    pub fn rep(&self, g: &Group) -> &RunResult {
        &self.results[g.rep]
    }

    /// A run's folder.
    pub fn run_dir(&self, r: &RunResult) -> PathBuf {
        self.out.join("runs").join(&r.spec.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_with_and_without_the_multiplier() {
        let dir = std::env::temp_dir().join(format!("wakesteer-metrics-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = dir.join("metrics.csv");
        std::fs::write(
            &m,
            "step,r_power,r_penalty,lambda,cost,cost_q\n10,0.1,0,,,\n20,0.2,-1,0.5,3,2.5\n30,0.3,-2,0.75,1,\n",
        )
        .unwrap();
        let (curve, lam) = read_metrics(&dir).unwrap();
        assert_eq!(curve.len(), 3);
        assert_eq!(curve[2], (30.0, 0.3, -2.0));
        let lam = lam.unwrap();
        assert_eq!(
            lam.step,
            vec![20.0, 30.0],
            "rows without lambda are left out"
        );
        assert_eq!(lam.final_lambda(), 0.75);
        assert_eq!(lam.cost, vec![3.0, 1.0]);
        assert!(lam.cost_q[1].is_nan());
        assert_eq!(LambdaTrace::tail_mean(&lam.cost), 1.0);
        assert!(LambdaTrace::tail_mean(&lam.cost_q).is_nan());
        std::fs::write(&m, "step,r_power,r_penalty\n10,0.1,0\n").unwrap();
        assert_eq!(read_metrics(&dir).unwrap().1, None, "a penalty run");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn representative_is_the_median_seed() {
        let mk = |seed: u64, r: f64| RunResult {
            spec: RunSpec {
                name: format!("s{seed}"),
                delta_max: crate::config::DeltaMax::Pct(20.0),
                seed,
            },
            eval: eval::EvalSummary {
                power_gain: 0.0,
                del_change: vec![],
                delta_pct_mean: 0.0,
                within_limit: 1.0,
                mean_yaw_deg: vec![],
                surrogate: Default::default(),
                rainflow: Default::default(),
                spin_up_s: 0.0,
                analysis_steps: 0,
                non_ok_steps: 0,
                yaw: Default::default(),
            },
            wall_s: 0.0,
            final_r_power: r,
            curve: vec![],
            lambda: None,
            validation: None,
        };
        let runs = [mk(1, 0.3), mk(2, 0.1), mk(3, 0.2)];
        let refs: Vec<&RunResult> = runs.iter().collect();
        assert_eq!(representative(&refs).unwrap().spec.seed, 3);
        let two: Vec<&RunResult> = runs[..2].iter().collect();
        assert_eq!(representative(&two).unwrap().spec.seed, 2, "lower median");
    }
}
