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

mod report;
mod rows;

pub use rows::{agreement_detail_from_rows, agreement_from_rows, RowsDetail, RowsError};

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
