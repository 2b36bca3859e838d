//! The study report rendered: `<out>/report.md` (results per Delta_max, the static-yaw
//! reference, yaw activity per turbine, the Lagrange multiplier, the figures, the paper's
//! findings checked) and `<out>/runs.csv`, from a [`Report`] value.

use super::figures::{self, lambda_png};
use super::findings::findings;
use super::plan::delta_label;
use super::results::{mean_std, LambdaTrace, Report, RunResult};
use crate::error::{Error, IoAt, Result};
use crate::static_yaw;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `runs.csv`'s header. The columns up to `train_wall_s` are the original ones (yaw travel
/// and reversals summed over the turbines); the per-turbine maxima of the agents' yaw
/// activity, the final multiplier and, for a validated run, the exported candidate with its
/// validation-box mean gain and worst-box fraction within follow (empty where the run has
/// none).
pub const RUNS_CSV_HEADER: &str = "run,delta_max,seed,power_gain,delta_rainflow_pct,delta_surrogate_pct,within_rainflow,within_surrogate,final_r_power,yaw_travel_deg_per_h,yaw_reversals_per_h,train_wall_s,yaw_travel_max_deg_per_h,yaw_reversals_max_per_h,yaw_duty_max,final_lambda,exported,validation_gain,validation_within_min";

/// A number with `prec` decimals, or an empty field for NaN / None.
fn field(v: Option<f64>, prec: usize) -> String {
    v.filter(|x| x.is_finite())
        .map_or(String::new(), |x| format!("{x:.prec$}"))
}

/// One line of `runs.csv`.
pub fn runs_csv_line(r: &RunResult) -> String {
    let y = &r.eval.yaw;
    let has = !y.turbines.is_empty();
    let (tsum, rsum) = y.agents_total();
    let max = y.agents_max();
    let duty = has.then(|| y.turbines.iter().map(|t| t.agents.duty).fold(0.0, f64::max));
    format!(
        "{},{},{},{:.6},{:.3},{:.3},{:.4},{:.4},{:.6},{},{},{:.1},{},{},{},{},{},{},{}",
        r.spec.name,
        delta_label(&r.spec.delta_max),
        r.spec.seed,
        r.eval.power_gain,
        r.eval.rainflow.delta_pct_mean,
        r.eval.surrogate.delta_pct_mean,
        r.eval.rainflow.within_limit,
        r.eval.surrogate.within_limit,
        r.final_r_power,
        field(has.then_some(tsum), 1),
        field(has.then_some(rsum), 2),
        r.wall_s,
        field(max.map(|m| m.0), 1),
        field(max.map(|m| m.1), 2),
        field(duty, 4),
        field(r.lambda.as_ref().map(LambdaTrace::final_lambda), 6),
        r.validation.as_ref().map_or("", |v| v.exported.as_str()),
        field(r.validation.as_ref().map(|v| v.mean_gain), 6),
        field(r.validation.as_ref().map(|v| v.min_within), 4),
    )
}

/// Write `report.md`, `runs.csv`, `figures/` and `policies/` from whatever runs have
/// finished. Returns the report's path.
pub fn write_report(out: &Path, static_pts: &[static_yaw::StaticPoint]) -> Result<PathBuf> {
    let rep = Report::load(out, static_pts)?;
    if rep.results.is_empty() {
        return Err(Error::Study(format!(
            "{}: no finished run to report on yet",
            out.display()
        )));
    }
    let mut csv = format!("{RUNS_CSV_HEADER}\n");
    for r in &rep.results {
        csv.push_str(&runs_csv_line(r));
        csv.push('\n');
    }
    std::fs::write(out.join("runs.csv"), csv).at(&out.join("runs.csv"))?;
    figures::write_all(&rep)?;
    let md = markdown(&rep)?;
    let p = out.join("report.md");
    std::fs::write(&p, md).at(&p)?;
    Ok(p)
}

/// The whole report.
pub fn markdown(rep: &Report) -> Result<String> {
    let mut md = String::new();
    header(rep, &mut md);
    results_table(rep, &mut md)?;
    yaw_section(rep, &mut md);
    super::other_boxes::section(rep, &mut md);
    super::deployment_band::section(rep, &mut md);
    validation_section(rep, &mut md);
    lambda_section(rep, &mut md);
    figures_section(rep, &mut md);
    findings(rep, &mut md);
    let disc = rep.out.join("discussion.md");
    if let Ok(text) = std::fs::read_to_string(&disc) {
        md.push_str("\n## Discussion\n\n");
        md.push_str(&text);
    }
    let _ = writeln!(
        md,
        "\n## Files\n\n`runs.csv` (one line per run), `static_yaw.csv` (every static setting \
         simulated), `policies/dmax-<Delta_max>.bin` (the representatives' blobs), \
         `study.toml` (the plan). The run folders (`runs/`) are not committed."
    );
    Ok(md)
}

/// How each validated run's choice on the validation boxes carried to the study's box.
fn validation_section(rep: &Report, md: &mut String) {
    let runs: Vec<&RunResult> = rep
        .results
        .iter()
        .filter(|r| r.validation.is_some())
        .collect();
    if runs.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n## The exported snapshot, chosen on validation boxes\n\n\
         Each run's `policy.bin` is the candidate (a snapshot every `validation.snapshot_every` \
         steps, the last policy, the best probe episode's) that gained most on the validation \
         boxes while within the limit by rainflow over `validation.within_min` of the analysis \
         region on every one of them (`<run>/validation.csv`, `trainer/src/validation.rs`); the \
         study's box took no part in the choice. Beside it, what that policy does on the \
         study's box.\n\n\
         | run | exported | feasible candidates | validation boxes: mean gain | worst box within | study's box: gain | within |\n\
         |---|---|---|---|---|---|---|"
    );
    for r in runs {
        let v = r.validation.as_ref().expect("filtered");
        let _ = writeln!(
            md,
            "| {} | {} | {} of {} | {:+.2} % | {:.0} % | {:+.2} % | {:.0} % |",
            r.spec.name,
            v.exported,
            v.feasible,
            v.candidates,
            100.0 * v.mean_gain,
            100.0 * v.min_within,
            100.0 * r.eval.power_gain,
            100.0 * r.eval.rainflow.within_limit,
        );
    }
}

fn header(rep: &Report, md: &mut String) {
    let study = &rep.study;
    let total_wall: f64 = rep.results.iter().map(|r| r.wall_s).sum();
    let _ = writeln!(
        md,
        "# The paper's study, reproduced with wakesteer\n\n\
         Generated by `trainer reproduce --report-only --out {}` from the run folders. \
         Base config `{}`; scale **{}** ({}); Delta_max {}; seeds {:?}. {} of {} runs finished. \
         Every run is evaluated through `runtime-nostd` on the unseen box seed {} ({} s after the \
         developed-flow spin-up, analysis region from {} s); DELs from the 10-minute \
         sliding-window rainflow DEL of the load model and from the surrogate, side by side. \
         Training wall time summed over the runs: {:.1} min.\n",
        rep.out.display(),
        study.config_path,
        study.scale,
        if study.scale < 1.0 {
            "steps, reset interval, learning start and box pool scaled: a quick look, not the paper's study"
        } else {
            "the paper's lengths"
        },
        study
            .delta_max
            .iter()
            .map(delta_label)
            .collect::<Vec<_>>()
            .join(", "),
        study.seeds,
        rep.results.len(),
        study.runs().len(),
        study.eval_box_seed,
        study.duration_s,
        study.analysis_from_s,
        total_wall / 60.0
    );
}

/// The learned gain over the best static gain under the same limit (None without a
/// reference or with a non-positive one).
pub fn static_ratio(gain: f64, pts: &[static_yaw::StaticPoint], limit: Option<f64>) -> Option<f64> {
    static_yaw::best_under(pts, limit)
        .filter(|b| b.power_gain > 0.0)
        .map(|b| gain / b.power_gain)
}

/// [`static_ratio`] as a percentage, or "-".
pub fn of_static(gain: f64, pts: &[static_yaw::StaticPoint], limit: Option<f64>) -> String {
    static_ratio(gain, pts, limit).map_or("-".into(), |r| format!("{:.0} %", 100.0 * r))
}

fn results_table(rep: &Report, md: &mut String) -> Result<()> {
    let (study, static_pts) = (&rep.study, &rep.static_pts);
    let _ = writeln!(
        md,
        "## Results per Delta_max\n\n\
         Power gain: mean over the analysis region against the greedy baseline on the same box; \
         mean +- standard deviation over seeds, and the representative's (the seed with the \
         median final training r_power). Delta: mean max-to-max DEL increase over the analysis \
         region (mean over seeds); within: fraction of the analysis region with Delta <= \
         Delta_max. Yaw activity: the representative's, summed over turbines, and in brackets \
         its largest turbine's (per turbine, agents against the baseline: the next section).\n\n\
         | Delta_max | seeds | power gain | representative | of the best static gain | Delta rainflow | Delta surrogate | within (rainflow / surrogate) | DEL change per turbine, rainflow (representative) | yaw travel | yaw reversals | training wall time per run |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in &rep.groups {
        let runs: Vec<&RunResult> = rep.runs_of(g).collect();
        let r0 = rep.rep(g);
        let gains: Vec<f64> = runs.iter().map(|r| 100.0 * r.eval.power_gain).collect();
        let (gm, gs) = mean_std(&gains);
        let m = |f: &dyn Fn(&RunResult) -> f64| {
            runs.iter().map(|r| f(r)).sum::<f64>() / runs.len() as f64
        };
        let dels: Vec<String> = r0
            .eval
            .rainflow
            .del_change
            .iter()
            .map(|d| format!("{:+.1} %", 100.0 * d))
            .collect();
        let (tsum, rsum) = r0.eval.yaw.agents_total();
        let (travel, revs) = r0
            .eval
            .yaw
            .agents_max()
            .map_or(("-".into(), "-".into()), |(t, r)| {
                (
                    format!("{tsum:.0} deg/h ({t:.0})"),
                    format!("{rsum:.1} /h ({r:.1})"),
                )
            });
        let _ = writeln!(
            md,
            "| {} | {} | {gm:+.2} +- {gs:.2} % | {:+.2} % (seed {}) | {} | {:+.1} pp | {:+.1} pp | {:.0} / {:.0} % | {} | {travel} | {revs} | {:.1} min |",
            g.label,
            runs.len(),
            100.0 * r0.eval.power_gain,
            r0.spec.seed,
            of_static(r0.eval.power_gain, static_pts, g.limit),
            m(&|r| r.eval.rainflow.delta_pct_mean),
            m(&|r| r.eval.surrogate.delta_pct_mean),
            100.0 * m(&|r| r.eval.rainflow.within_limit),
            100.0 * m(&|r| r.eval.surrogate.within_limit),
            dels.join(" / "),
            m(&|r| r.wall_s) / 60.0
        );
    }
    md.push('\n');
    if static_pts.is_empty() {
        md.push_str("No static-yaw reference (the search was skipped).\n\n");
        return Ok(());
    }
    let _ = writeln!(
        md,
        "**Upper reference: the best static yaw** of the first two turbines on the same box \
         and protocol (third turbine at 0; grid at {} deg over +-{} deg, refined at {} deg \
         within half a coarse step of each objective's best; {} settings simulated; constraint: mean rainflow \
         Delta over the analysis region <= Delta_max):\n\n\
         | constraint | yaw WT0 / WT1 | power gain | Delta rainflow |\n|---|---|---|---|",
        study.static_coarse_deg,
        study.base()?.env.yaw_limit_deg,
        study.static_fine_deg,
        static_pts.len()
    );
    let mut lims: Vec<Option<f64>> = vec![None];
    lims.extend(study.delta_max.iter().filter_map(|d| d.pct().map(Some)));
    for l in lims {
        if let Some(b) = static_yaw::best_under(static_pts, l) {
            let _ = writeln!(
                md,
                "| {} | {:+.0} / {:+.0} deg | {:+.2} % | {:+.1} pp |",
                l.map_or("none".into(), |x| format!("Delta <= {x} pp")),
                b.yaw0_deg,
                b.yaw1_deg,
                100.0 * b.power_gain,
                b.delta_rainflow_pct
            );
        }
    }
    md.push('\n');
    attainable_section(rep, md);
    deployable_section(rep, md);
    Ok(())
}

/// The representative of `limit`'s gain as a percentage of a reference's `gain` ("-" when
/// the study has no such Delta_max or the reference gains nothing).
fn representative_over(rep: &Report, limit: Option<f64>, gain: f64) -> String {
    rep.groups
        .iter()
        .find(|g| g.limit == limit)
        .map(|g| rep.rep(g).eval.power_gain)
        .filter(|_| gain > 0.0)
        .map_or("-".into(), |learned| {
            format!("{:.0} %", 100.0 * learned / gain)
        })
}

/// The static reference under the evaluation's within-the-limit criterion
/// (`attainable.rs`), when the study has computed it, and the learned representative
/// against it.
fn attainable_section(rep: &Report, md: &mut String) {
    let found = super::attainable::read_attainable(&rep.out.join("static_attainable.csv"));
    if found.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "**The same grid under the learned policies' criterion**: the best setting whose \
         rainflow Delta stays within the limit over at least {:.0} % of the analysis region \
         (the upper reference bounds only the mean, so its settings spend much of the region \
         above the limit; `static_attainable.csv`, `attainable.rs`). Like the upper \
         reference it is chosen on the evaluation box itself.\n\n\
         | constraint | yaw WT0 / WT1 | power gain | Delta rainflow (mean) | within | settings simulated | of the upper reference | learned representative / this |\n\
         |---|---|---|---|---|---|---|---|",
        100.0 * super::attainable::WITHIN_MIN
    );
    for a in &found {
        let learned = representative_over(rep, Some(a.limit), a.point.power_gain);
        let _ = writeln!(
            md,
            "| Delta <= {} pp | {:+.0} / {:+.0} deg | {:+.2} % | {:+.1} pp | {:.0} % | {} | {} | {learned} |",
            a.limit,
            a.point.yaw0_deg,
            a.point.yaw1_deg,
            100.0 * a.point.power_gain,
            a.point.delta_rainflow_pct,
            100.0 * a.within,
            a.tried,
            of_static(a.point.power_gain, &rep.static_pts, Some(a.limit)),
        );
    }
    md.push('\n');
}

/// The deployable static reference (`deployable.rs`), when the study has computed it: the
/// setting chosen on training boxes, on the evaluation box, and the learned representative
/// against it.
fn deployable_section(rep: &Report, md: &mut String) {
    let deployed = super::deployable::read_deployed(&rep.out.join("static_deployed.csv"));
    if deployed.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "**Deployable reference: the static setting chosen without the evaluation box** \
         (best mean gain under the limit on the first {} training boxes, same grid and \
         protocol; `static_deployed.csv`, `deployable.rs`), then run on the evaluation box. The \
         upper reference above picks, from the evaluation box's own loads, the settings whose \
         Delta happens to be low there; this one is what a user without that knowledge \
         would deploy.\n\n\
         | constraint | yaw WT0 / WT1 | training boxes: gain / Delta | evaluation box: gain / Delta | within the limit (mean) | of the upper reference | learned representative / this |\n\
         |---|---|---|---|---|---|---|",
        super::deployable::TRAINING_BOXES
    );
    for d in &deployed {
        let e = d.on_eval;
        let within = d.limit.map_or("-".into(), |l| {
            if e.delta_rainflow_pct <= l {
                "yes".to_string()
            } else {
                "**no**".to_string()
            }
        });
        let learned = representative_over(rep, d.limit, e.power_gain);
        let _ = writeln!(
            md,
            "| {} | {:+.0} / {:+.0} deg | {:+.2} % / {:+.1} pp | {:+.2} % / {:+.1} pp | {within} | {} | {learned} |",
            d.limit.map_or("none".into(), |x| format!("Delta <= {x} pp")),
            e.yaw0_deg,
            e.yaw1_deg,
            100.0 * d.on_training.power_gain,
            d.on_training.delta_rainflow_pct,
            100.0 * e.power_gain,
            e.delta_rainflow_pct,
            of_static(e.power_gain, &rep.static_pts, d.limit),
        );
    }
    md.push('\n');
}

/// Yaw activity per run and turbine, agents against the baseline, from each evaluation's
/// `summary.toml`.
fn yaw_section(rep: &Report, md: &mut String) {
    let lim = rep
        .results
        .iter()
        .find(|r| !r.eval.yaw.turbines.is_empty())
        .map(|r| r.eval.yaw.clone())
        .unwrap_or_default();
    let _ = writeln!(
        md,
        "## Yaw activity per turbine\n\n\
         Every run's evaluation over the analysis region, from its own `summary.toml`: yaw \
         travel, direction reversals (steps moving more than {} deg) and duty (time the drive \
         moves) of each turbine, agents / greedy baseline. Acceptance limits per turbine: at \
         most {} deg/h travel and {} reversals/h (WFCRL's cap: 10 % duty at 0.25 deg/s); \
         exceedances in bold; R marks each Delta_max's representative.\n\n\
         | run | turbine | travel, agents / baseline | reversals, agents / baseline | duty, agents / baseline | within limits |\n\
         |---|---|---|---|---|---|",
        lim.motion_threshold_deg, lim.max_travel_deg_per_h, lim.max_reversals_per_h
    );
    let (mut within, mut measured) = (0, 0);
    for g in &rep.groups {
        for r in rep.runs_of(g) {
            let name = if rep.rep(g).spec.name == r.spec.name {
                format!("{} (R)", r.spec.name)
            } else {
                r.spec.name.clone()
            };
            let y = &r.eval.yaw;
            if y.turbines.is_empty() {
                let _ = writeln!(
                    md,
                    "| {name} | - | not in this evaluation's summary (evaluated before yaw activity was recorded) | | | |"
                );
                continue;
            }
            measured += 1;
            if y.exceeding().is_empty() {
                within += 1;
            }
            let bold = |v: f64, l: f64, s: String| {
                if v > l {
                    format!("**{s}**")
                } else {
                    s
                }
            };
            for (i, t) in y.turbines.iter().enumerate() {
                let (a, b) = (&t.agents, &t.baseline);
                let _ = writeln!(
                    md,
                    "| {name} | {i} | {} / {:.1} deg/h | {} / {:.1} /h | {:.1} / {:.1} % | {} |",
                    bold(
                        a.travel_deg_per_h,
                        y.max_travel_deg_per_h,
                        format!("{:.1}", a.travel_deg_per_h)
                    ),
                    b.travel_deg_per_h,
                    bold(
                        a.reversals_per_h,
                        y.max_reversals_per_h,
                        format!("{:.1}", a.reversals_per_h)
                    ),
                    b.reversals_per_h,
                    100.0 * a.duty,
                    100.0 * b.duty,
                    if t.agents_within_limits {
                        "yes"
                    } else {
                        "**no**"
                    }
                );
            }
        }
    }
    let _ = writeln!(
        md,
        "\n{within} of {measured} evaluated runs keep every turbine within both limits.\n"
    );
}

/// The Lagrange multiplier's trajectory per Delta_max, or that the runs used the penalty.
fn lambda_section(rep: &Report, md: &mut String) {
    md.push_str("## Lagrange multiplier\n\n");
    if rep.results.iter().all(|r| r.lambda.is_none()) {
        md.push_str(
            "No run logged a multiplier (`metrics.csv` has no `lambda` column): the runs used \
             the paper's penalty (`constraint = \"penalty\"`), a fixed weight on the Delta \
             excess in the reward.\n\n",
        );
        return;
    }
    md.push_str(
        "Runs trained with `constraint = \"lagrangian\"` log the multiplier (`lambda`), the \
         pooled measured constraint cost (`cost`) and the critics' cost estimate (`cost_q`) \
         per vector step in `metrics.csv`. Final lambda: the last logged value; cost and cost_q: \
         means over the last 10 % of the logged rows.\n\n\
         | run | final lambda | cost (last 10 %) | cost_q (last 10 %) |\n|---|---|---|---|\n",
    );
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v:.4}")
        } else {
            "-".into()
        }
    };
    for g in &rep.groups {
        for r in rep.runs_of(g) {
            let _ = match &r.lambda {
                Some(l) => writeln!(
                    md,
                    "| {} | {} | {} | {} |",
                    r.spec.name,
                    num(l.final_lambda()),
                    num(LambdaTrace::tail_mean(&l.cost)),
                    num(LambdaTrace::tail_mean(&l.cost_q))
                ),
                // An unconstrained run has no constraint to weigh, whatever its method.
                None if r.spec.delta_max.pct().is_none() => {
                    writeln!(md, "| {} | - (unconstrained) | | |", r.spec.name)
                }
                None => writeln!(md, "| {} | - (penalty run) | | |", r.spec.name),
            };
        }
    }
    md.push('\n');
    for g in &rep.groups {
        if rep.runs_of(g).any(|r| r.lambda.is_some()) {
            let _ = writeln!(
                md,
                "Delta_max {l}: lambda over training for every run, and the measured cost \
                 against the critics' estimate:\n\n![lambda Delta_max {l}](figures/{})\n",
                lambda_png(&g.label),
                l = g.label
            );
        }
    }
}

fn figures_section(rep: &Report, md: &mut String) {
    md.push_str(
        "## Figures\n\n\
         Training (the paper's training figure): r_power and r_penalty against cumulative \
         environment steps, binned, mean and seed range per Delta_max.\n\n\
         ![training](figures/training.png)\n\n\
         Farm power of the representative agents against the greedy baseline (analysis region \
         shaded):\n\n![power](figures/power.png)\n\n\
         Commanded yaw per turbine:\n\n![yaw](figures/yaw.png)\n\n",
    );
    if !rep.static_pts.is_empty() {
        md.push_str(
            "Static yaw settings and learned policies, power against rainflow Delta:\n\n\
             ![static vs learned](figures/static_vs_learned.png)\n\n",
        );
    }
    for g in &rep.groups {
        let _ = writeln!(
            md,
            "Delta_max {l}: per-turbine DEL (both estimators) with the limit and the analysis \
             region, and the Delta histograms with mean and 5/95 % (the paper's Fig. 4a/b):\n\n\
             ![DEL Delta_max {l}](figures/del_timeseries_dmax-{l}.png)\n\
             ![histogram Delta_max {l}](figures/del_histogram_dmax-{l}.png)\n",
            l = g.label
        );
    }
}
