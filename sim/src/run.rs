//! `sim run` as a library call: step a farm for a duration and write one CSV row per step
//! (per turbine: power, yaw, rotor wind, thrust, nacelle sensors, and optionally the
//! surrogate's DEL estimate and the 10-minute sliding-window rainflow DEL), returning the
//! means the command prints and the series it plots.

use crate::farm::Farm;
use crate::loads::surrogate::DelSurrogate;
use crate::loads::{damage_equivalent_load, FarmLoads, FlapLoads, N_REF_10MIN, WOHLER_M_BLADE};
use std::io::Write;

/// Start of the DEL averages and of the sliding-window rainflow columns, s (one window).
pub const DEL_FROM_S: f64 = 600.0;

/// What a run records besides the flow.
#[derive(Default)]
pub struct RunOutputs<'a> {
    /// Add `del_est_<i>` (the surrogate's estimate from the sector windows).
    pub surrogate: Option<&'a DelSurrogate>,
    /// Add `del_rainflow_<i>` (empty before 600 s) and the last-600-s rainflow DEL.
    pub loads: bool,
}

/// What a run returns.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    /// Steps simulated.
    pub steps: u64,
    /// Mean power per turbine over the run, kW.
    pub mean_power_kw: Vec<f64>,
    /// Mean surrogate DEL estimate per turbine from 600 s, kNm (with a surrogate).
    pub mean_del_estimate_knm: Option<Vec<f64>>,
    /// Rainflow DEL of each turbine's flapwise moment over the last 600 s, kNm (with loads).
    pub del_rainflow_last_600s_knm: Option<Vec<f64>>,
    /// (t, power per turbine, yaw per turbine) per step, for the plot.
    pub series: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

/// The CSV header of a run of `n` turbines.
pub fn csv_header(n: usize, outputs: &RunOutputs<'_>) -> String {
    let mut cols = vec![
        "power_kw",
        "yaw_deg",
        "rotor_ws",
        "ct",
        "nacelle_ws",
        "nacelle_wd",
    ];
    if outputs.surrogate.is_some() {
        cols.push("del_est");
    }
    if outputs.loads {
        cols.push("del_rainflow");
    }
    let mut header = vec!["t_s".to_string()];
    for col in cols {
        header.extend((0..n).map(|i| format!("{col}_{i}")));
    }
    header.join(",")
}

/// Step `farm` `steps` times, writing the header and one row per step to `csv`;
/// `each_step` is called after every step (a progress bar).
pub fn run_farm(
    farm: &mut Farm,
    steps: u64,
    outputs: &RunOutputs<'_>,
    csv: &mut impl Write,
    mut each_step: impl FnMut(),
) -> std::io::Result<RunSummary> {
    let n = farm.turbines().len();
    let dt = farm.config().dt_s;
    writeln!(csv, "{}", csv_header(n, outputs))?;
    let mut flap: Vec<FlapLoads> = if outputs.loads {
        (0..n).map(|i| FlapLoads::new(i, 10)).collect()
    } else {
        vec![]
    };
    let mut farm_loads = outputs.loads.then(|| FarmLoads::new(n, DEL_FROM_S, dt));
    let mut rf = vec![0.0; n];
    let (mut del_sum, mut del_count) = (vec![0.0; n], 0usize);
    let mut series: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        farm.step();
        let ts = farm.turbines();
        let mut row = vec![format!("{:.3}", farm.time_s())];
        row.extend(ts.iter().map(|t| format!("{:.3}", t.power_kw)));
        row.extend(ts.iter().map(|t| format!("{:.4}", t.actuator.yaw_deg)));
        row.extend(ts.iter().map(|t| format!("{:.4}", t.rotor_ws_ms)));
        row.extend(ts.iter().map(|t| format!("{:.4}", t.ct)));
        row.extend(ts.iter().map(|t| format!("{:.4}", t.nacelle_ws_ms)));
        row.extend(ts.iter().map(|t| format!("{:.3}", t.nacelle_wd_deg)));
        if let Some(s) = outputs.surrogate {
            let d = farm.del_estimates(s);
            row.extend(d.iter().map(|v| format!("{v:.2}")));
            if farm.time_s() >= DEL_FROM_S {
                del_sum.iter_mut().zip(&d).for_each(|(a, b)| *a += b);
                del_count += 1;
            }
        }
        for f in flap.iter_mut() {
            f.record(farm);
        }
        if let Some(fl) = farm_loads.as_mut() {
            fl.record(farm);
            if farm.time_s() >= DEL_FROM_S - 1e-9 {
                fl.dels_into(&mut rf);
                row.extend(rf.iter().map(|v| format!("{v:.2}")));
            } else {
                row.extend(std::iter::repeat_n(String::new(), n));
            }
        }
        writeln!(csv, "{}", row.join(","))?;
        let ts = farm.turbines();
        series.push((
            farm.time_s(),
            ts.iter().map(|t| t.power_kw).collect(),
            ts.iter().map(|t| t.actuator.yaw_deg).collect(),
        ));
        each_step();
    }
    csv.flush()?;
    let k = series.len().max(1) as f64;
    Ok(RunSummary {
        steps,
        mean_power_kw: (0..n)
            .map(|i| series.iter().map(|s| s.1[i]).sum::<f64>() / k)
            .collect(),
        mean_del_estimate_knm: (del_count > 0)
            .then(|| del_sum.iter().map(|s| s / del_count as f64).collect()),
        del_rainflow_last_600s_knm: outputs.loads.then(|| {
            flap.iter()
                .map(|f| {
                    let from = f
                        .series_knm
                        .len()
                        .saturating_sub((DEL_FROM_S * f.rate_hz(dt)) as usize);
                    damage_equivalent_load(&f.series_knm[from..], WOHLER_M_BLADE, N_REF_10MIN)
                })
                .collect()
        }),
        series,
    })
}

/// The farm's hub-height streamwise wind now, on a grid of `cell_m` cells covering the
/// rotors with two diameters of margin upstream and to the sides and four downstream, as a
/// PNG heat map with the rotors marked (wind frame: the wind blows toward +x). Feature
/// `figures` (default).
#[cfg(feature = "figures")]
pub fn flow_png(
    farm: &Farm,
    cell_m: f64,
    title: &str,
    path: &std::path::Path,
) -> Result<(), wakesteer_plot::PlotError> {
    let d = crate::turbine::ROTOR_DIAMETER_M;
    let pts: Vec<(f64, f64)> = farm.turbines().iter().map(|t| (t.x_m, t.y_m)).collect();
    let fold = |f: fn(f64, f64) -> f64, init: f64, g: fn(&(f64, f64)) -> f64| {
        pts.iter().map(g).fold(init, f)
    };
    let (xmin, xmax) = (
        fold(f64::min, f64::INFINITY, |p| p.0) - 2.0 * d,
        fold(f64::max, f64::NEG_INFINITY, |p| p.0) + 4.0 * d,
    );
    let (ymin, ymax) = (
        fold(f64::min, f64::INFINITY, |p| p.1) - 2.0 * d,
        fold(f64::max, f64::NEG_INFINITY, |p| p.1) + 2.0 * d,
    );
    let cell = cell_m.max(1.0);
    let axis = |lo: f64, hi: f64| -> Vec<f64> {
        let n = (((hi - lo) / cell).ceil() as usize).max(2);
        (0..n).map(|k| lo + (k as f64 + 0.5) * cell).collect()
    };
    let (xs, ys) = (axis(xmin, xmax), axis(ymin, ymax));
    let values: Vec<f64> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| farm.hub_height_u(x, y)))
        .collect();
    let ws = farm.config().ws_ms;
    wakesteer_plot::field_png(
        path,
        &wakesteer_plot::FieldPanel {
            title,
            xs: &xs,
            ys: &ys,
            values: &values,
            range: (0.4 * ws, 1.15 * ws),
            markers: &pts,
            unit: "hub-height wind speed [m/s]",
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::farm::{FarmConfig, FarmModels};
    use crate::pool::BoxSpec;
    use std::sync::Arc;

    #[test]
    fn a_run_writes_one_row_per_step_with_the_header_columns() {
        let turb = BoxSpec::small(10.0, 0.05).generate(5).shared();
        let cfg = FarmConfig::paper(6.0);
        let models = Arc::new(FarmModels::new(&cfg, 1));
        let mut farm = Farm::new(cfg, turb, models);
        let mut csv = Vec::new();
        let outputs = RunOutputs {
            surrogate: None,
            loads: true,
        };
        let s = run_farm(&mut farm, 620, &outputs, &mut csv, || {}).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 621);
        let cols = lines[0].split(',').count();
        assert_eq!(cols, 1 + 7 * 3);
        assert!(lines.iter().all(|l| l.split(',').count() == cols));
        // Rainflow columns are empty before 600 s and filled after.
        assert!(lines[100].ends_with(",,,"));
        assert!(!lines[620].ends_with(','));
        assert_eq!(s.mean_power_kw.len(), 3);
        assert!(s
            .del_rainflow_last_600s_knm
            .unwrap()
            .iter()
            .all(|d| *d > 0.0));
        assert!(s.mean_del_estimate_knm.is_none());
    }
}
