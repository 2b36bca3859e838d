//! `trainer eval`: the exported actors deployed through `runtime-nostd` (what the turbine
//! runs, not tch) against the greedy baseline on an unseen box, from the developed flow at
//! zero yaw; time series and a summary over the analysis region (from 1000 s, paper).
//!
//! Both farms simulate the blade-root flapwise moment of every turbine, so the DEL change is
//! reported twice, side by side: from the surrogate (what the reward used in the paper) and
//! from the 10-minute sliding-window rainflow DEL of the load model (the paper's Fig. 4a
//! estimator, which a user can check against the loads themselves).
//!
//! The yaw activity of every turbine of both farms (travel, reversals, duty; [`activity`])
//! is measured on the same analysis region and written beside the DEL figures: a table in
//! `summary.md` with the acceptance limits, and `[yaw]` in `summary.toml`, the
//! machine-readable summary that `trainer reproduce` reads.

use crate::config::{Config, DelEstimator};
use crate::env::{farm_config, DelPair, FarmEnv};
use crate::error::{Error, IoAt, Result};
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use wakesteer_export::runtime::{Controller, Policy, ScadaSample, Status};
use wakesteer_export::AlignedBytes;
use wakesteer_plot::{histogram_png, line_panels_png, HistPanel, LinePanel};
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::{FarmModels, TurbulenceBox};

pub mod activity;
pub mod many_boxes;
pub use activity::{yaw_activity, TurbineActivity, YawActivity, YawSummary};
pub use many_boxes::{boxes_markdown, WITHIN_MIN};

/// One estimator's DEL figures over the analysis region.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct EstimatorSummary {
    /// Mean DEL change per turbine (agents vs baseline), fraction.
    pub del_change: Vec<f64>,
    /// Mean max-to-max DEL increase, percent points.
    pub delta_pct_mean: f64,
    /// 5th percentile of Delta, pp.
    pub delta_p5: f64,
    /// 95th percentile of Delta, pp.
    pub delta_p95: f64,
    /// Fraction of analysis steps with Delta <= Delta_max (1 if unconstrained).
    pub within_limit: f64,
}

/// Evaluation summary (also written as `summary.toml`, which `trainer reproduce` reads).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct EvalSummary {
    /// Mean farm power gain over the baseline in the analysis region.
    pub power_gain: f64,
    /// Mean DEL change per turbine from the reward's estimator, fraction.
    pub del_change: Vec<f64>,
    /// Mean max-to-max DEL increase from the reward's estimator, percent points.
    pub delta_pct_mean: f64,
    /// Fraction of analysis steps within Delta_max, reward's estimator.
    pub within_limit: f64,
    /// Mean yaw per turbine in the analysis region, deg.
    pub mean_yaw_deg: Vec<f64>,
    /// The surrogate's figures.
    pub surrogate: EstimatorSummary,
    /// The sliding-window rainflow figures.
    pub rainflow: EstimatorSummary,
    /// Developed-flow spin-up before the first action, simulated s.
    pub spin_up_s: f64,
    /// Steps in the analysis region.
    pub analysis_steps: usize,
    /// Steps at which some controller did not report `ok`.
    pub non_ok_steps: usize,
    /// Yaw activity per turbine, agents and baseline, with the acceptance limits (empty in
    /// a summary written before it was recorded).
    #[serde(default)]
    pub yaw: YawSummary,
}

/// `name` with every character other than letters, digits, `-`, `_` and `.` replaced by `_`,
/// for a folder name built from a file name.
pub fn dir_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The folder `trainer eval` writes into, inside the run folder: `eval-box<seed>` for a
/// generated box, `eval-<file stem>` for a box file (characters other than letters, digits,
/// `-`, `_` and `.` become `_`).
pub fn eval_dir_name(box_file: Option<&Path>, box_seed: u64) -> String {
    match box_file.and_then(|p| p.file_stem()) {
        Some(stem) => format!("eval-{}", dir_safe(&stem.to_string_lossy())),
        None => format!("eval-box{box_seed}"),
    }
}

fn status_name(s: Status) -> &'static str {
    match s {
        Status::Ok => "ok",
        Status::WarmingUp => "warming_up",
        Status::SensorFault => "sensor_fault",
        Status::NetworkFault => "network_fault",
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (pos - lo as f64) * (sorted[hi] - sorted[lo])
}

fn summarise(steps: &[&DelPair], delta_max: Option<f64>) -> EstimatorSummary {
    let n = steps.first().map_or(0, |p| p.agent.len());
    let kf = steps.len().max(1) as f64;
    let mut deltas: Vec<f64> = steps.iter().map(|p| p.delta_pct).collect();
    deltas.sort_by(|a, b| a.total_cmp(b));
    EstimatorSummary {
        del_change: (0..n)
            .map(|i| {
                let a: f64 = steps.iter().map(|p| p.agent[i]).sum();
                let b: f64 = steps.iter().map(|p| p.baseline[i]).sum();
                if b > 0.0 {
                    a / b - 1.0
                } else {
                    0.0
                }
            })
            .collect(),
        delta_pct_mean: deltas.iter().sum::<f64>() / kf,
        delta_p5: percentile(&deltas, 0.05),
        delta_p95: percentile(&deltas, 0.95),
        within_limit: within_fraction(&deltas, delta_max),
    }
}

/// The fraction of the steps whose Delta (`deltas`, pp) is within `delta_max` (all of them
/// when unconstrained; 0 for no steps): how a policy, and the static reference under the
/// same criterion, are scored.
pub fn within_fraction(deltas: &[f64], delta_max: Option<f64>) -> f64 {
    deltas
        .iter()
        .filter(|&&d| delta_max.is_none_or(|m| d <= m))
        .count() as f64
        / deltas.len().max(1) as f64
}

/// Refuse an evaluation box that the run trained on: seeds `box_seed .. box_seed +
/// box_pool` of the config make its training pool.
pub fn check_unseen_box(cfg: &Config, box_seed: u64) -> Result<()> {
    let (lo, n) = (cfg.env.box_seed, cfg.env.box_pool as u64);
    if (lo..lo + n).contains(&box_seed) {
        return Err(Error::Usage(format!(
            "--box-seed {box_seed} is inside this run's training pool (seeds {lo}..={}): \
             an evaluation there measures memory, not generalisation; choose a seed outside it, \
             e.g. {}",
            lo + n - 1,
            (lo + n).max(1000)
        )));
    }
    Ok(())
}

/// The evaluation's environment: both farms developed at zero yaw on `turb`, with the load
/// model, reset (one warm-up step). Evaluation and the static-yaw reference start from it.
pub fn evaluation_env(cfg: &Config, turb: Arc<TurbulenceBox>) -> Result<FarmEnv> {
    let e = &cfg.env;
    let surrogate = Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?);
    let models = Arc::new(FarmModels::new(&farm_config(e)?, 7));
    let mut eval_cfg = e.clone();
    eval_cfg.warmup_steps = 1;
    let mut env = FarmEnv::developed(&eval_cfg, turb, models, surrogate, true)?;
    env.reset();
    Ok(env)
}

/// Evaluate `policy_path` on `turb` for `duration_s` after the developed-flow spin-up;
/// writes `timeseries.csv`, `summary.toml`, `eval.png`, `del_timeseries.png` and
/// `del_histogram.png` into `out` and returns the summary.
pub fn evaluate(
    cfg: &Config,
    policy_path: &Path,
    turb: Arc<TurbulenceBox>,
    duration_s: f64,
    analysis_from_s: f64,
    out: &Path,
) -> Result<EvalSummary> {
    let e = &cfg.env;
    let bytes = AlignedBytes::read(policy_path).at(policy_path)?;
    let policy = Policy::from_bytes(bytes.as_bytes()).map_err(|source| Error::Blob {
        path: policy_path.into(),
        source,
    })?;
    let mut ctrls: Vec<Controller> = (0..e.n_turbines)
        .map(|t| Controller::new(&policy, t as u8))
        .collect::<Result<_, _>>()?;
    let mut env = evaluation_env(cfg, turb)?;
    let spin_up_s = env.spin_up_steps() as f64 * e.sim_dt_s;
    std::fs::create_dir_all(out).at(out)?;
    let ts_path = out.join("timeseries.csv");
    let mut ts = std::io::BufWriter::new(std::fs::File::create(&ts_path).at(&ts_path)?);
    let n = e.n_turbines;
    let cols: Vec<String> = [
        "power_agent_kw",
        "power_baseline_kw",
        "yaw_deg",
        "del_agent",
        "del_baseline",
        "del_rainflow_agent",
        "del_rainflow_baseline",
        "status",
    ]
    .iter()
    .flat_map(|c| (0..n).map(move |i| format!("{c}_{i}")))
    .collect();
    writeln!(
        ts,
        "t_s,{},delta_pct,delta_rainflow_pct,status",
        cols.join(",")
    )
    .at(&ts_path)?;
    let steps = (duration_s / e.control_interval_s).round() as usize;
    let (mut pa, mut pb) = (0.0, 0.0);
    let mut yaw_sum = vec![0.0; n];
    let mut series = Vec::new();
    let mut kept: Vec<(f64, DelPair, DelPair)> = Vec::new();
    let mut non_ok_steps = 0;
    // Actual yaw of every turbine of both farms, from the position before the first step.
    let yaw_now = |f: &wakesteer_sim::Farm| -> Vec<f64> {
        f.turbines().iter().map(|x| x.actuator.yaw_deg).collect()
    };
    let mut yaw_agents: Vec<Vec<f64>> = yaw_now(env.agents_farm())
        .into_iter()
        .map(|y| vec![y])
        .collect();
    let mut yaw_base: Vec<Vec<f64>> = yaw_now(env.baseline_farm())
        .into_iter()
        .map(|y| vec![y])
        .collect();
    for k in 0..steps {
        let (ws, wd) = FarmEnv::global_wind(env.agents_farm());
        let mut statuses = Vec::with_capacity(n);
        let setpoints: Vec<f64> = ctrls
            .iter_mut()
            .enumerate()
            .map(|(t, c)| {
                let yaw = env.agents_farm().turbines()[t].actuator.yaw_deg;
                let cmd = c.step(&ScadaSample {
                    wind_speed_ms: ws as f32,
                    wind_direction_deg: wd as f32,
                    yaw_offset_deg: yaw as f32,
                });
                statuses.push(cmd.status);
                cmd.yaw_offset_deg as f64
            })
            .collect();
        let r = env
            .step_setpoints(&setpoints)
            .map_err(|source| Error::Env {
                at: format!("evaluation step {k}"),
                source,
            })?;
        let rainflow = r
            .rainflow
            .clone()
            .ok_or_else(|| Error::Config("evaluation needs the load model".into()))?;
        let t = (k + 1) as f64 * e.control_interval_s;
        let turbines = env.agents_farm().turbines();
        let base = env.baseline_farm().turbines();
        // The farm's status is its worst controller's (ok < warming up < sensor < network).
        let worst = statuses
            .iter()
            .copied()
            .max_by_key(|s| *s as u8)
            .unwrap_or(Status::Ok);
        if worst != Status::Ok {
            non_ok_steps += 1;
        }
        let mut row = vec![format!("{t:.0}")];
        row.extend(turbines.iter().map(|x| format!("{:.2}", x.power_kw)));
        row.extend(base.iter().map(|x| format!("{:.2}", x.power_kw)));
        row.extend(
            turbines
                .iter()
                .map(|x| format!("{:.3}", x.actuator.yaw_deg)),
        );
        row.extend(r.surrogate.agent.iter().map(|x| format!("{x:.2}")));
        row.extend(r.surrogate.baseline.iter().map(|x| format!("{x:.2}")));
        row.extend(rainflow.agent.iter().map(|x| format!("{x:.2}")));
        row.extend(rainflow.baseline.iter().map(|x| format!("{x:.2}")));
        row.extend(statuses.iter().map(|s| status_name(*s).to_string()));
        writeln!(
            ts,
            "{},{:.3},{:.3},{}",
            row.join(","),
            r.surrogate.delta_pct,
            rainflow.delta_pct,
            status_name(worst)
        )
        .at(&ts_path)?;
        series.push((
            t,
            turbines.iter().map(|x| x.power_kw).collect::<Vec<_>>(),
            turbines
                .iter()
                .map(|x| x.actuator.yaw_deg)
                .collect::<Vec<_>>(),
        ));
        for i in 0..n {
            yaw_agents[i].push(turbines[i].actuator.yaw_deg);
            yaw_base[i].push(base[i].actuator.yaw_deg);
        }
        if t >= analysis_from_s {
            pa += r.power_agent_kw;
            pb += r.power_baseline_kw;
            for i in 0..n {
                yaw_sum[i] += turbines[i].actuator.yaw_deg;
            }
        }
        kept.push((t, r.surrogate, rainflow));
    }
    ts.flush().at(&ts_path)?;
    wakesteer_plot::power_yaw_png(&out.join("eval.png"), &series)?;
    let analysis: Vec<&(f64, DelPair, DelPair)> =
        kept.iter().filter(|k| k.0 >= analysis_from_s).collect();
    let dm = e.delta_max.pct();
    let sur = summarise(&analysis.iter().map(|k| &k.1).collect::<Vec<_>>(), dm);
    let rf = summarise(&analysis.iter().map(|k| &k.2).collect::<Vec<_>>(), dm);
    del_figures(out, &kept, analysis_from_s, dm, &sur, &rf)?;
    let kf = analysis.len().max(1) as f64;
    // Yaw series k + 1 is the position after step k: the analysis region's series starts at
    // the position before its first step.
    let first = kept.len() - analysis.len();
    let region =
        |v: &[Vec<f64>]| -> Vec<Vec<f64>> { v.iter().map(|y| y[first..].to_vec()).collect() };
    let yaw = YawSummary::from_series(
        &region(&yaw_agents),
        &region(&yaw_base),
        e.control_interval_s,
        e.yaw_rate_deg_s,
    );
    let used = match e.del_estimator {
        DelEstimator::Surrogate => &sur,
        DelEstimator::Rainflow => &rf,
    };
    let summary = EvalSummary {
        power_gain: if pb > 0.0 { pa / pb - 1.0 } else { 0.0 },
        del_change: used.del_change.clone(),
        delta_pct_mean: used.delta_pct_mean,
        within_limit: used.within_limit,
        mean_yaw_deg: yaw_sum.iter().map(|y| y / kf).collect(),
        surrogate: sur,
        rainflow: rf,
        spin_up_s,
        analysis_steps: analysis.len(),
        non_ok_steps,
        yaw,
    };
    let toml = toml::to_string(&summary)?;
    std::fs::write(out.join("summary.toml"), toml).at(&out.join("summary.toml"))?;
    Ok(summary)
}

/// Fig. 4a/b of the paper for both estimators: each turbine's DEL relative to the baseline
/// farm's largest DEL at the same time (its max over turbines is Delta) with the limit line
/// and the analysis region, the absolute rainflow DELs, and histograms of Delta with mean
/// and 5/95 percentiles.
fn del_figures(
    out: &Path,
    kept: &[(f64, DelPair, DelPair)],
    analysis_from_s: f64,
    delta_max: Option<f64>,
    sur: &EstimatorSummary,
    rf: &EstimatorSummary,
) -> Result<()> {
    let n = kept.first().map_or(0, |k| k.1.agent.len());
    let t_end = kept.last().map_or(0.0, |k| k.0);
    let rel = |p: &DelPair, i: usize| {
        let b = p.baseline.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        100.0 * (p.agent[i] / b - 1.0)
    };
    let limit: Vec<(String, f64)> = delta_max
        .map(|d| vec![(format!("Delta_max {d} pp"), d)])
        .unwrap_or_default();
    let rel_panel =
        |title: &'static str, pick: &dyn Fn(&(f64, DelPair, DelPair)) -> &DelPair| LinePanel {
            title,
            y_label: "DEL vs baseline max [%]",
            series: (0..n)
                .map(|i| {
                    (
                        format!("WT{i}"),
                        i,
                        false,
                        kept.iter().map(|k| (k.0, rel(pick(k), i))).collect(),
                    )
                })
                .collect(),
            hlines: limit.clone(),
            shade: Some((analysis_from_s, t_end)),
        };
    let abs_panel = LinePanel {
        title: "rainflow DEL per turbine: agents (solid) and greedy baseline (dashed)",
        y_label: "DEL [kNm]",
        series: (0..n)
            .flat_map(|i| {
                [
                    (
                        format!("WT{i} agents"),
                        i,
                        false,
                        kept.iter().map(|k| (k.0, k.2.agent[i])).collect(),
                    ),
                    (
                        format!("WT{i} baseline"),
                        i,
                        true,
                        kept.iter().map(|k| (k.0, k.2.baseline[i])).collect(),
                    ),
                ]
            })
            .collect(),
        hlines: vec![],
        shade: Some((analysis_from_s, t_end)),
    };
    line_panels_png(
        &out.join("del_timeseries.png"),
        "time since the first action [s] (shaded: analysis region)",
        &[
            rel_panel(
                "10-minute sliding-window rainflow DEL of each turbine relative to the baseline's largest",
                &|k| &k.2,
            ),
            rel_panel(
                "surrogate DEL of each turbine relative to the baseline's largest",
                &|k| &k.1,
            ),
            abs_panel,
        ],
    )?;
    let analysis: Vec<&(f64, DelPair, DelPair)> =
        kept.iter().filter(|k| k.0 >= analysis_from_s).collect();
    let hist = |title: &'static str, vals: Vec<f64>, s: &EstimatorSummary| {
        let mut vlines = vec![
            (
                format!("mean {:+.1}", s.delta_pct_mean),
                s.delta_pct_mean,
                1,
            ),
            (format!("5th pct {:+.1}", s.delta_p5), s.delta_p5, 2),
            (format!("95th pct {:+.1}", s.delta_p95), s.delta_p95, 2),
        ];
        if let Some(d) = delta_max {
            vlines.push((format!("Delta_max {d}"), d, 99));
        }
        HistPanel {
            title,
            x_label: "max-to-max DEL increase Delta [pp]",
            y_label: "fraction of steps",
            values: vals,
            bins: 30,
            vlines,
        }
    };
    Ok(histogram_png(
        &out.join("del_histogram.png"),
        &[
            hist(
                "Delta from sliding-window rainflow DEL",
                analysis.iter().map(|k| k.2.delta_pct).collect(),
                rf,
            ),
            hist(
                "Delta from the surrogate",
                analysis.iter().map(|k| k.1.delta_pct).collect(),
                sur,
            ),
        ],
    )?)
}

impl EvalSummary {
    /// The summary table (`summary.md`, also printed).
    pub fn markdown(
        &self,
        run: &Path,
        box_seed: Option<u64>,
        duration_s: f64,
        analysis_from_s: f64,
        cfg: &Config,
    ) -> String {
        let lim = cfg
            .env
            .delta_max
            .pct()
            .map_or("none".into(), |d| format!("{d} pp"));
        let which = box_seed.map_or("given box".to_string(), |s| format!("box seed {s}"));
        let est = match cfg.env.del_estimator {
            DelEstimator::Surrogate => "surrogate",
            DelEstimator::Rainflow => "rainflow",
        };
        let mut t = format!(
            "# Evaluation of {}\n\nUnseen box ({which}); {:.0} s developed-flow spin-up at zero yaw, then {duration_s} s \
             with the policy, analysis from {analysis_from_s} s ({} control steps). The exported policy runs \
             through runtime-nostd. DELs from both estimators: the surrogate (sector inputs) and the \
             10-minute sliding-window rainflow DEL of the simulated blade-root flapwise moment; the \
             reward was trained on the {est}. Delta_max: {lim}.\n\n\
             | quantity | value |\n|---|---|\n| mean farm power gain over the greedy baseline | {:+.2} % |\n",
            run.display(),
            self.spin_up_s,
            self.analysis_steps,
            100.0 * self.power_gain
        );
        for (i, y) in self.mean_yaw_deg.iter().enumerate() {
            t.push_str(&format!("| turbine {i}: mean yaw | {y:+.1} deg |\n"));
        }
        t.push_str(&format!(
            "| control steps with a controller status other than ok | {} |\n\n\
             | DEL | rainflow (load model) | surrogate |\n|---|---|---|\n",
            self.non_ok_steps
        ));
        for i in 0..self.rainflow.del_change.len() {
            t.push_str(&format!(
                "| turbine {i}: mean DEL change | {:+.1} % | {:+.1} % |\n",
                100.0 * self.rainflow.del_change[i],
                100.0 * self.surrogate.del_change[i]
            ));
        }
        let (r, s) = (&self.rainflow, &self.surrogate);
        t.push_str(&format!(
            "| max-to-max DEL increase Delta, mean | {:+.1} pp | {:+.1} pp |\n\
             | Delta, 5th / 95th percentile | {:+.1} / {:+.1} pp | {:+.1} / {:+.1} pp |\n\
             | fraction of the analysis region within Delta_max ({lim}) | {:.0} % | {:.0} % |\n",
            r.delta_pct_mean,
            s.delta_pct_mean,
            r.delta_p5,
            r.delta_p95,
            s.delta_p5,
            s.delta_p95,
            100.0 * r.within_limit,
            100.0 * s.within_limit
        ));
        let yaw = self.yaw.markdown();
        if !yaw.is_empty() {
            t.push('\n');
            t.push_str(&yaw);
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_fraction_counts_steps_at_or_below_the_limit() {
        assert_eq!(within_fraction(&[1.0, 20.0, 20.5, 30.0], Some(20.0)), 0.5);
        assert_eq!(within_fraction(&[], Some(20.0)), 0.0);
        assert_eq!(within_fraction(&[1.0, 50.0], None), 1.0);
    }

    #[test]
    fn the_eval_folder_is_named_after_the_box() {
        assert_eq!(eval_dir_name(None, 1000), "eval-box1000");
        assert_eq!(
            eval_dir_name(Some(Path::new("boxes/ws10_ti5 seed7.bin")), 1000),
            "eval-ws10_ti5_seed7"
        );
        assert_eq!(
            eval_dir_name(Some(Path::new("/data/mybox")), 3),
            "eval-mybox"
        );
    }
}
