//! The DEL surrogate checked where the reward uses it: the paper's case (3 x SWT-2.3-93 at
//! 6 D) on boxes the surrogate never saw, a yawed farm against the greedy baseline from the
//! same developed flow, and the run-mean max-to-max Delta from the surrogate compared with
//! the Delta from 10-minute sliding-window rainflow DEL on the load model (the estimator of
//! the paper's Fig. 4a), per yaw setting and per turbine.

use super::sliding::FarmLoads;
use super::surrogate::DelSurrogate;
use crate::farm::{Farm, FarmConfig, FarmModels};
use crate::turbulence_box::{BoxError, TurbulenceBox};
use std::sync::Arc;

/// A flow condition of the check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckCondition {
    /// Wind speed, m/s.
    pub ws_ms: f64,
    /// TI.
    pub ti: f64,
}

/// The yaw settings (deg) of the first two turbines (the third stays at 0).
pub fn default_settings() -> Vec<[f64; 2]> {
    vec![
        [-30.0, 0.0],
        [-20.0, 0.0],
        [-10.0, 0.0],
        [10.0, 0.0],
        [20.0, 0.0],
        [30.0, 0.0],
        [-20.0, -20.0],
        [20.0, 20.0],
        [-30.0, -15.0],
        [30.0, 15.0],
        [-25.0, -25.0],
        [25.0, 25.0],
        [0.0, -20.0],
        [0.0, 20.0],
        [-20.0, 20.0],
        [20.0, -20.0],
    ]
}

/// Per-control-step DELs of one farm: `[step][turbine]` (surrogate, rainflow), kNm.
#[derive(Clone, Debug, Default)]
pub struct DelTrace {
    /// Surrogate estimates.
    pub surrogate: Vec<Vec<f64>>,
    /// Sliding-window rainflow DELs.
    pub rainflow: Vec<Vec<f64>>,
    /// Surrogate inputs at each step, per turbine.
    pub features: Vec<Vec<[f32; super::surrogate::SURROGATE_INPUTS]>>,
}

/// One box's run of the check: the baseline's trace and one trace per setting.
#[derive(Clone, Debug)]
pub struct BoxRun {
    /// Control-step times from the first yaw command, s.
    pub t_s: Vec<f64>,
    /// Baseline (all yaw 0).
    pub baseline: DelTrace,
    /// Per setting.
    pub settings: Vec<DelTrace>,
}

/// Run the check on one box: spin up the farm at zero yaw (developed flow, loads recorded
/// from the wakes' arrival), then from that state the baseline and every setting for
/// `duration_s`, recording every `interval_s` from `analysis_from_s`.
pub fn run_box(
    cond: CheckCondition,
    turb: Arc<TurbulenceBox>,
    surrogate: &DelSurrogate,
    settings: &[[f64; 2]],
    duration_s: f64,
    analysis_from_s: f64,
    interval_s: f64,
) -> BoxRun {
    let mut cfg = FarmConfig::paper(6.0);
    cfg.ws_ms = cond.ws_ms;
    cfg.ti = cond.ti;
    let n = cfg.turbines_xy_m.len();
    let dt = cfg.dt_s;
    let models = Arc::new(FarmModels::new(&cfg, 7));
    let mut farm = Farm::new(cfg.clone(), turb, models);
    let mut loads = FarmLoads::new(n, cfg.sensor_window_s, dt);
    farm.spin_up(|f, arrived| {
        if arrived {
            loads.record(f)
        }
    });
    let sub = (interval_s / dt).round() as usize;
    let steps = (duration_s / interval_s).round() as usize;
    let mut t_s = Vec::new();
    let mut trace = |yaw: &[f64], record_t: bool| {
        let mut f = farm.clone();
        let mut l = loads.clone();
        f.set_yaw_setpoints(yaw);
        let mut out = DelTrace::default();
        for k in 0..steps {
            for _ in 0..sub {
                f.step();
                l.record(&f);
            }
            let t = (k + 1) as f64 * interval_s;
            if t >= analysis_from_s - 1e-9 {
                if record_t {
                    t_s.push(t);
                }
                out.surrogate.push(f.del_estimates(surrogate));
                out.rainflow.push(l.dels());
                out.features
                    .push((0..n).map(|i| f.surrogate_features(i)).collect());
            }
        }
        out
    };
    let baseline = trace(&vec![0.0; n], true);
    let settings = settings
        .iter()
        .map(|s| {
            let mut y = vec![0.0; n];
            y[0] = s[0];
            y[1] = s[1];
            trace(&y, false)
        })
        .collect();
    BoxRun {
        t_s,
        baseline,
        settings,
    }
}

/// Max-to-max DEL increase, percent points (the reward's definition, shared).
pub use super::max_to_max_delta_pct as delta_pct;

/// The check's result for one setting, averaged over steps and boxes.
#[derive(Clone, Debug)]
pub struct SettingResult {
    /// Yaw of the first two turbines, deg.
    pub yaw_deg: [f64; 2],
    /// Run-mean Delta from rainflow, pp (mean over boxes).
    pub delta_rainflow: f64,
    /// Run-mean Delta from the surrogate, pp.
    pub delta_surrogate: f64,
    /// Box-to-box standard deviation of (surrogate - rainflow) Delta, pp.
    pub diff_std_boxes: f64,
    /// Per turbine: mean DEL, rainflow and surrogate, kNm (agents' farm).
    pub del_rainflow: Vec<f64>,
    /// See `del_rainflow`.
    pub del_surrogate: Vec<f64>,
    /// Per-box run-mean Deltas (rainflow, surrogate).
    pub per_box: Vec<(f64, f64)>,
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n.max(1) as f64
}

/// Summarise box runs: one result per setting, plus the baseline's per-turbine DELs
/// (rainflow, surrogate) as the first element of the returned pair.
pub fn summarise(
    runs: &[BoxRun],
    settings: &[[f64; 2]],
) -> ((Vec<f64>, Vec<f64>), Vec<SettingResult>) {
    let n = runs[0].baseline.rainflow[0].len();
    let per_turbine = |tr: &dyn Fn(&BoxRun) -> &Vec<Vec<f64>>| -> Vec<f64> {
        (0..n)
            .map(|i| mean(runs.iter().map(|r| mean(tr(r).iter().map(|d| d[i])))))
            .collect()
    };
    let base = (
        per_turbine(&|r| &r.baseline.rainflow),
        per_turbine(&|r| &r.baseline.surrogate),
    );
    let results = settings
        .iter()
        .enumerate()
        .map(|(s, &yaw_deg)| {
            let per_box: Vec<(f64, f64)> = runs
                .iter()
                .map(|r| {
                    let tr = &r.settings[s];
                    let rf = mean(
                        tr.rainflow
                            .iter()
                            .zip(&r.baseline.rainflow)
                            .map(|(a, b)| delta_pct(a, b)),
                    );
                    let su = mean(
                        tr.surrogate
                            .iter()
                            .zip(&r.baseline.surrogate)
                            .map(|(a, b)| delta_pct(a, b)),
                    );
                    (rf, su)
                })
                .collect();
            let d_rf = mean(per_box.iter().map(|p| p.0));
            let d_su = mean(per_box.iter().map(|p| p.1));
            let diff_mean = d_su - d_rf;
            let var = mean(per_box.iter().map(|p| (p.1 - p.0 - diff_mean).powi(2)));
            SettingResult {
                yaw_deg,
                delta_rainflow: d_rf,
                delta_surrogate: d_su,
                diff_std_boxes: (var * per_box.len() as f64 / (per_box.len().max(2) - 1) as f64)
                    .sqrt(),
                del_rainflow: per_turbine(&|r| &r.settings[s].rainflow),
                del_surrogate: per_turbine(&|r| &r.settings[s].surrogate),
                per_box,
            }
        })
        .collect();
    (base, results)
}

/// One condition of the check: the condition, the baseline's per-turbine mean DELs
/// (rainflow, surrogate), one result per setting, and the raw box runs.
pub type ConditionResult = (
    CheckCondition,
    (Vec<f64>, Vec<f64>),
    Vec<SettingResult>,
    Vec<BoxRun>,
);

/// Summary numbers per condition, keyed by (wind speed m/s, TI).
pub type ConditionStats = ((f64, f64), CheckStats);

/// The whole check: conditions x held-out boxes, in parallel.
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// Per condition.
    pub conditions: Vec<ConditionResult>,
    /// Box seeds used.
    pub box_seeds: Vec<u64>,
    /// Settings.
    pub settings: Vec<[f64; 2]>,
}

/// Run the check: for every condition, `box_seeds` boxes opened by `open_box(cond, seed)`,
/// on `threads` worker threads.
#[allow(clippy::too_many_arguments)]
pub fn run_check(
    conditions: &[CheckCondition],
    box_seeds: &[u64],
    open_box: &(dyn Fn(CheckCondition, u64) -> Result<Arc<TurbulenceBox>, BoxError> + Sync),
    surrogate: &DelSurrogate,
    settings: &[[f64; 2]],
    duration_s: f64,
    analysis_from_s: f64,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<CheckReport, BoxError> {
    let jobs: Vec<(usize, u64)> = (0..conditions.len())
        .flat_map(|c| box_seeds.iter().map(move |&s| (c, s)))
        .collect();
    let mut runs = crate::parallel::map_in_order(&jobs, threads, |&(c, seed)| {
        let cond = conditions[c];
        let r = open_box(cond, seed).map(|turb| {
            run_box(
                cond,
                turb,
                surrogate,
                settings,
                duration_s,
                analysis_from_s,
                10.0,
            )
        });
        progress();
        r
    })
    .into_iter();
    let mut out = Vec::new();
    for &cond in conditions {
        let box_runs: Vec<BoxRun> = (0..box_seeds.len())
            .map(|_| runs.next().expect("one run per job"))
            .collect::<Result<_, _>>()?;
        let (base, res) = summarise(&box_runs, settings);
        out.push((cond, base, res, box_runs));
    }
    Ok(CheckReport {
        conditions: out,
        box_seeds: box_seeds.to_vec(),
        settings: settings.to_vec(),
    })
}

impl CheckReport {
    /// Markdown tables, one per condition, with the summary lines the acceptance reads.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        for (cond, base, res, _) in &self.conditions {
            let n = base.0.len();
            s.push_str(&format!(
                "\n### {} m/s, TI {:.0} % ({} held-out boxes)\n\n",
                cond.ws_ms,
                cond.ti * 100.0,
                self.box_seeds.len()
            ));
            s.push_str("| yaw WT0 / WT1 [deg] | Delta rainflow [pp] | Delta surrogate [pp] | difference [pp] | box-to-box std of the difference [pp] |");
            for i in 0..n {
                s.push_str(&format!(" WT{i} DEL rainflow / surrogate [kNm] |"));
            }
            s.push_str("\n|---|---|---|---|---|");
            s.push_str(&"---|".repeat(n));
            s.push('\n');
            s.push_str("| baseline 0 / 0 | | | | |");
            for i in 0..n {
                s.push_str(&format!(
                    " {:.0} / {:.0} ({:+.1} %) |",
                    base.0[i],
                    base.1[i],
                    100.0 * (base.1[i] / base.0[i] - 1.0)
                ));
            }
            s.push('\n');
            for r in res {
                s.push_str(&format!(
                    "| {:+.0} / {:+.0} | {:+.1} | {:+.1} | {:+.1} | {:.1} |",
                    r.yaw_deg[0],
                    r.yaw_deg[1],
                    r.delta_rainflow,
                    r.delta_surrogate,
                    r.delta_surrogate - r.delta_rainflow,
                    r.diff_std_boxes
                ));
                for i in 0..n {
                    s.push_str(&format!(
                        " {:.0} / {:.0} ({:+.1} %) |",
                        r.del_rainflow[i],
                        r.del_surrogate[i],
                        100.0 * (r.del_surrogate[i] / r.del_rainflow[i] - 1.0)
                    ));
                }
                s.push('\n');
            }
            let st = self.stats_of(res, base);
            s.push_str(&format!(
                "\nDelta difference: mean |surrogate - rainflow| {:.2} pp, worst {:.2} pp; \
                 per-turbine mean DEL: worst {:.1} %; realisation noise (box-to-box std of the \
                 difference / sqrt(boxes)), mean over settings: {:.2} pp\n",
                st.mean_abs_diff_pp, st.worst_abs_diff_pp, st.worst_del_pct, st.noise_pp
            ));
        }
        s
    }

    fn stats_of(&self, res: &[SettingResult], base: &(Vec<f64>, Vec<f64>)) -> CheckStats {
        let diffs: Vec<f64> = res
            .iter()
            .map(|r| (r.delta_surrogate - r.delta_rainflow).abs())
            .collect();
        let mut worst_del = base
            .0
            .iter()
            .zip(&base.1)
            .map(|(a, b)| (b / a - 1.0).abs())
            .fold(0.0, f64::max);
        for r in res {
            for (a, b) in r.del_rainflow.iter().zip(&r.del_surrogate) {
                worst_del = worst_del.max((b / a - 1.0).abs());
            }
        }
        let nb = self.box_seeds.len().max(1) as f64;
        CheckStats {
            mean_abs_diff_pp: mean(diffs.iter().copied()),
            worst_abs_diff_pp: diffs.iter().cloned().fold(0.0, f64::max),
            worst_del_pct: 100.0 * worst_del,
            noise_pp: mean(res.iter().map(|r| r.diff_std_boxes / nb.sqrt())),
        }
    }

    /// The acceptance numbers per condition.
    pub fn stats(&self) -> Vec<(CheckCondition, CheckStats)> {
        self.conditions
            .iter()
            .map(|(c, b, r, _)| (*c, self.stats_of(r, b)))
            .collect()
    }

    /// CSV of the table (one row per condition and setting; the baseline as setting "base").
    pub fn csv(&self) -> String {
        let mut s = String::from("ws_ms,ti,yaw0_deg,yaw1_deg,delta_rainflow_pp,delta_surrogate_pp,diff_std_boxes_pp,del_rainflow_0,del_rainflow_1,del_rainflow_2,del_surrogate_0,del_surrogate_1,del_surrogate_2\n");
        for (c, base, res, _) in &self.conditions {
            let f = |v: &[f64]| {
                v.iter()
                    .map(|x| format!("{x:.2}"))
                    .collect::<Vec<_>>()
                    .join(",")
            };
            s.push_str(&format!(
                "{},{},base,base,0,0,0,{},{}\n",
                c.ws_ms,
                c.ti,
                f(&base.0),
                f(&base.1)
            ));
            for r in res {
                s.push_str(&format!(
                    "{},{},{},{},{:.3},{:.3},{:.3},{},{}\n",
                    c.ws_ms,
                    c.ti,
                    r.yaw_deg[0],
                    r.yaw_deg[1],
                    r.delta_rainflow,
                    r.delta_surrogate,
                    r.diff_std_boxes,
                    f(&r.del_rainflow),
                    f(&r.del_surrogate)
                ));
            }
        }
        s
    }

    /// Recorded rows for the regression test: every `every`-th analysis step of the first
    /// `boxes` boxes, baseline and settings, the surrogate's inputs, its estimate and the
    /// rainflow DEL. Columns: ws_ms, ti, box, setting (-1 = baseline), t_s, turbine, the
    /// surrogate's inputs (`FEATURE_NAMES`, in order), del_surrogate, del_rainflow.
    pub fn recorded_rows(&self, boxes: usize, every: usize) -> String {
        let mut s = format!(
            "ws_ms,ti,box,setting,t_s,turbine,{},del_surrogate,del_rainflow\n",
            super::surrogate::FEATURE_NAMES.join(",")
        );
        for (c, _, _, runs) in &self.conditions {
            for (b, run) in runs.iter().enumerate().take(boxes) {
                let traces = std::iter::once((-1i64, &run.baseline))
                    .chain(run.settings.iter().enumerate().map(|(k, t)| (k as i64, t)));
                for (setting, tr) in traces {
                    for k in (0..run.t_s.len()).step_by(every.max(1)) {
                        for i in 0..tr.features[k].len() {
                            let x = tr.features[k][i];
                            let xs: Vec<String> = x.iter().map(|v| format!("{v:.6}")).collect();
                            s.push_str(&format!(
                                "{},{},{b},{setting},{:.0},{i},{},{:.4},{:.4}\n",
                                c.ws_ms,
                                c.ti,
                                run.t_s[k],
                                xs.join(","),
                                tr.surrogate[k][i],
                                tr.rainflow[k][i]
                            ));
                        }
                    }
                }
            }
        }
        s
    }
}

/// Summary numbers of one condition.
#[derive(Clone, Copy, Debug)]
pub struct CheckStats {
    /// Mean over settings of |Delta surrogate - Delta rainflow|, pp.
    pub mean_abs_diff_pp: f64,
    /// Worst setting, pp.
    pub worst_abs_diff_pp: f64,
    /// Worst per-turbine mean DEL error (baseline and settings), %.
    pub worst_del_pct: f64,
    /// Mean standard error of the difference from the box-to-box spread, pp.
    pub noise_pp: f64,
}

/// The check recomputed from recorded rows ([`CheckReport::recorded_rows`]) with `surrogate`:
/// per condition (ws, ti), the mean and worst |Delta surrogate - Delta rainflow| over the
/// settings (pp) and the worst per-turbine mean DEL error (%), from the rows' steps only.
/// Also returns the largest relative difference between `surrogate` and the recorded
/// surrogate column (0 when the rows were made with this file). Lets `trainer surrogate fit`
/// score a new network where the reward uses it without simulating, and the shipped file's
/// test check it against the recorded subset of the table.
pub fn agreement_from_rows(
    text: &str,
    surrogate: &DelSurrogate,
) -> Result<(Vec<ConditionStats>, f64), RowsError> {
    let (stats, _, worst) = agreement_detail_from_rows(text, surrogate)?;
    Ok((stats, worst))
}

/// A recorded rows file (`--rows-out`) that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RowsError {
    /// No header line.
    #[error("empty rows file")]
    Empty,
    /// A column the surrogate or the check needs is not in the header.
    #[error("rows file: no column {0}")]
    MissingColumn(String),
    /// A field is missing or not a number.
    #[error("rows file: line {line}: bad column {column}")]
    BadValue {
        /// 1-based line number.
        line: usize,
        /// The column's name.
        column: String,
    },
}

/// One setting's line of [`agreement_detail_from_rows`]: (condition, setting index or -1 for
/// the baseline, Delta rainflow, Delta surrogate, per-turbine mean DEL rainflow, surrogate).
pub type RowsDetail = ((f64, f64), i64, f64, f64, Vec<f64>, Vec<f64>);

/// [`agreement_from_rows`] with the per-setting lines.
pub fn agreement_detail_from_rows(
    text: &str,
    surrogate: &DelSurrogate,
) -> Result<(Vec<ConditionStats>, Vec<RowsDetail>, f64), RowsError> {
    let mut detail = Vec::new();
    use std::collections::BTreeMap;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or(RowsError::Empty)?.split(',').collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|c| *c == n)
            .ok_or_else(|| RowsError::MissingColumn(n.to_string()))
    };
    let (cw, ct, cb, cs, ctt, ctu) = (
        col("ws_ms")?,
        col("ti")?,
        col("box")?,
        col("setting")?,
        col("t_s")?,
        col("turbine")?,
    );
    let fcols: Vec<usize> = super::surrogate::FEATURE_NAMES[..surrogate.input_dim()]
        .iter()
        .map(|f| {
            super::surrogate::feature_column_index(&header, f)
                .ok_or_else(|| RowsError::MissingColumn(f.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let (cps, crf) = (col("del_surrogate")?, col("del_rainflow")?);
    // (ws, ti) bits -> (box, setting, t) -> per turbine (turbine, surrogate, rainflow)
    type Key = (i64, i64, i64);
    type Steps = BTreeMap<Key, Vec<(usize, f64, f64)>>;
    let mut by: BTreeMap<(u64, u64), Steps> = BTreeMap::new();
    let mut worst_file = 0.0f64;
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<&str> = l.split(',').collect();
        let num = |i: usize| -> Result<f64, RowsError> {
            v.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| RowsError::BadValue {
                    line: k + 2,
                    column: header[i].to_string(),
                })
        };
        let mut x = [0f32; super::surrogate::SURROGATE_INPUTS];
        for (j, &c) in fcols.iter().enumerate() {
            x[j] = num(c)? as f32;
        }
        let p = surrogate.predict(&x);
        let rec = num(cps)?;
        worst_file = worst_file.max((p - rec).abs() / rec.abs().max(1.0));
        by.entry((num(cw)?.to_bits(), num(ct)?.to_bits()))
            .or_default()
            .entry((num(cb)? as i64, num(cs)? as i64, num(ctt)? as i64))
            .or_default()
            .push((num(ctu)? as usize, p, num(crf)?));
    }
    let mut out = Vec::new();
    for ((w, t), steps) in &by {
        let per = |key: &Key| -> Option<(Vec<f64>, Vec<f64>)> {
            let r = steps.get(key)?;
            let n = r.iter().map(|x| x.0).max()? + 1;
            let (mut s, mut f) = (vec![0.0; n], vec![0.0; n]);
            for &(i, p, rf) in r {
                s[i] = p;
                f[i] = rf;
            }
            Some((s, f))
        };
        let settings: std::collections::BTreeSet<i64> =
            steps.keys().map(|k| k.1).filter(|&s| s >= 0).collect();
        let mut diffs = Vec::new();
        let mut worst_del = 0.0f64;
        let mut setting_list: Vec<i64> = vec![-1];
        setting_list.extend(settings.iter().copied());
        for &s in &setting_list {
            let (mut d_rf, mut d_su, mut m) = (0.0, 0.0, 0usize);
            let mut del_sum: Vec<(f64, f64)> = Vec::new();
            for key in steps.keys().filter(|k| k.1 == s) {
                let Some((su, rf)) = per(key) else { continue };
                let Some((bsu, brf)) = per(&(key.0, -1, key.2)) else {
                    continue;
                };
                d_rf += delta_pct(&rf, &brf);
                d_su += delta_pct(&su, &bsu);
                m += 1;
                del_sum.resize(su.len(), (0.0, 0.0));
                for i in 0..su.len() {
                    del_sum[i].0 += rf[i];
                    del_sum[i].1 += su[i];
                }
            }
            if m == 0 {
                continue;
            }
            for (a, b) in &del_sum {
                worst_del = worst_del.max((b / a - 1.0).abs());
            }
            let mf = m as f64;
            detail.push((
                (f64::from_bits(*w), f64::from_bits(*t)),
                s,
                d_rf / mf,
                d_su / mf,
                del_sum.iter().map(|x| x.0 / mf).collect(),
                del_sum.iter().map(|x| x.1 / mf).collect(),
            ));
            if s >= 0 {
                diffs.push(((d_su - d_rf) / m as f64).abs());
            }
        }
        out.push((
            (f64::from_bits(*w), f64::from_bits(*t)),
            CheckStats {
                mean_abs_diff_pp: mean(diffs.iter().copied()),
                worst_abs_diff_pp: diffs.iter().cloned().fold(0.0, f64::max),
                worst_del_pct: 100.0 * worst_del,
                noise_pp: f64::NAN,
            },
        ));
    }
    Ok((out, detail, worst_file))
}
