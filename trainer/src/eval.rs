//! `trainer eval`: the exported actors deployed through `runtime-nostd` (what the turbine
//! runs, not tch) against the greedy baseline on an unseen box, from zero yaw; time series
//! and a summary over the analysis region (from 1000 s, paper).

use crate::config::Config;
use crate::env::{farm_config, FarmEnv};
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use wakesteer_export::runtime::{Controller, Policy, ScadaSample};
use wakesteer_export::AlignedBytes;
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::{FarmModels, TurbulenceBox};

/// Evaluation summary.
#[derive(Clone, Debug)]
pub struct EvalSummary {
    /// Mean farm power gain over the baseline in the analysis region.
    pub power_gain: f64,
    /// Mean DEL change per turbine (agents vs baseline), fraction.
    pub del_change: Vec<f64>,
    /// Mean max-to-max DEL increase, percent points.
    pub delta_pct_mean: f64,
    /// Fraction of analysis steps with Delta <= Delta_max (1 if unconstrained).
    pub within_limit: f64,
    /// Mean yaw per turbine in the analysis region, deg.
    pub mean_yaw_deg: Vec<f64>,
}

/// Evaluate `policy_path` on `turb` for `duration_s`; writes `timeseries.csv` and
/// `eval.png` into `out` and returns the summary.
pub fn evaluate(
    cfg: &Config,
    policy_path: &Path,
    turb: Arc<TurbulenceBox>,
    duration_s: f64,
    analysis_from_s: f64,
    out: &Path,
) -> Result<EvalSummary, String> {
    let e = &cfg.env;
    let bytes =
        AlignedBytes::read(policy_path).map_err(|x| format!("{}: {x}", policy_path.display()))?;
    let policy = Policy::from_bytes(bytes.as_bytes())
        .map_err(|x| format!("{}: {x}", policy_path.display()))?;
    let mut ctrls: Vec<Controller> = (0..e.n_turbines)
        .map(|t| Controller::new(&policy, t as u8).map_err(|x| x.to_string()))
        .collect::<Result<_, _>>()?;
    let surrogate = Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?);
    let models = Arc::new(FarmModels::new(&farm_config(e), 7));
    let mut eval_cfg = e.clone();
    eval_cfg.warmup_steps = 1;
    let mut env = FarmEnv::new(&eval_cfg, turb, models, surrogate);
    env.reset();
    std::fs::create_dir_all(out).map_err(|x| x.to_string())?;
    let mut ts = std::io::BufWriter::new(
        std::fs::File::create(out.join("timeseries.csv")).map_err(|x| x.to_string())?,
    );
    let n = e.n_turbines;
    let cols: Vec<String> = [
        "power_agent_kw",
        "power_baseline_kw",
        "yaw_deg",
        "del_agent",
        "del_baseline",
    ]
    .iter()
    .flat_map(|c| (0..n).map(move |i| format!("{c}_{i}")))
    .collect();
    writeln!(ts, "t_s,{},delta_pct,status", cols.join(",")).map_err(|x| x.to_string())?;
    let steps = (duration_s / e.control_interval_s).round() as usize;
    let (mut pa, mut pb, mut k_an, mut within, mut delta_sum) = (0.0, 0.0, 0usize, 0usize, 0.0);
    let mut del_a = vec![0.0; n];
    let mut del_b = vec![0.0; n];
    let mut yaw_sum = vec![0.0; n];
    let mut series = Vec::new();
    for k in 0..steps {
        let (ws, wd) = FarmEnv::global_wind(env.agents_farm());
        let setpoints: Vec<f64> = ctrls
            .iter_mut()
            .enumerate()
            .map(|(t, c)| {
                let yaw = env.agents_farm().turbines()[t].actuator.yaw_deg;
                c.step(&ScadaSample {
                    wind_speed_ms: ws as f32,
                    wind_direction_deg: wd as f32,
                    yaw_offset_deg: yaw as f32,
                })
                .yaw_offset_deg as f64
            })
            .collect();
        let r = env.step_setpoints(&setpoints);
        let t = (k + 1) as f64 * e.control_interval_s;
        let turbines = env.agents_farm().turbines();
        let base = env.baseline_farm().turbines();
        let mut row = vec![format!("{t:.0}")];
        row.extend(turbines.iter().map(|x| format!("{:.2}", x.power_kw)));
        row.extend(base.iter().map(|x| format!("{:.2}", x.power_kw)));
        row.extend(
            turbines
                .iter()
                .map(|x| format!("{:.3}", x.actuator.yaw_deg)),
        );
        row.extend(r.del_agent.iter().map(|x| format!("{x:.2}")));
        row.extend(r.del_baseline.iter().map(|x| format!("{x:.2}")));
        writeln!(ts, "{},{:.3},ok", row.join(","), r.reward.delta_pct)
            .map_err(|x| x.to_string())?;
        series.push((
            t,
            turbines.iter().map(|x| x.power_kw).collect::<Vec<_>>(),
            turbines
                .iter()
                .map(|x| x.actuator.yaw_deg)
                .collect::<Vec<_>>(),
        ));
        if t >= analysis_from_s {
            pa += r.power_agent_kw;
            pb += r.power_baseline_kw;
            for i in 0..n {
                del_a[i] += r.del_agent[i];
                del_b[i] += r.del_baseline[i];
                yaw_sum[i] += turbines[i].actuator.yaw_deg;
            }
            delta_sum += r.reward.delta_pct;
            if e.delta_max.pct().is_none_or(|d| r.reward.delta_pct <= d) {
                within += 1;
            }
            k_an += 1;
        }
    }
    ts.flush().map_err(|x| x.to_string())?;
    wakesteer_sim::plot::power_yaw_png(&out.join("eval.png"), &series)?;
    let kf = k_an.max(1) as f64;
    Ok(EvalSummary {
        power_gain: if pb > 0.0 { pa / pb - 1.0 } else { 0.0 },
        del_change: (0..n)
            .map(|i| {
                if del_b[i] > 0.0 {
                    del_a[i] / del_b[i] - 1.0
                } else {
                    0.0
                }
            })
            .collect(),
        delta_pct_mean: delta_sum / kf,
        within_limit: within as f64 / kf,
        mean_yaw_deg: yaw_sum.iter().map(|y| y / kf).collect(),
    })
}
