//! The check's outputs: the markdown tables, the CSV table, the recorded rows (surrogate
//! inputs and both DELs, for `trainer surrogate fit --check-rows` and the regression test)
//! and the scatter figure (Delta in percent points, DEL in kNm).

use super::*;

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
            crate::loads::surrogate::FEATURE_NAMES.join(",")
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

#[cfg(feature = "figures")]
impl CheckReport {
    /// The scatter figure at `path`: run-mean max-to-max Delta from the surrogate against
    /// rainflow (pp, band +-4 pp), and per-turbine mean DEL (kNm, band +-10 %), one series
    /// per condition. Feature `figures` (default).
    pub fn scatter_png(&self, path: &std::path::Path) -> Result<(), wakesteer_plot::PlotError> {
        use wakesteer_plot::{scatter_png, ScatterPanel};
        let label = |c: &CheckCondition| format!("{} m/s, TI {:.0} %", c.ws_ms, c.ti * 100.0);
        let deltas = self
            .conditions
            .iter()
            .map(|(c, _, r, _)| {
                (
                    label(c),
                    r.iter()
                        .map(|x| (x.delta_rainflow, x.delta_surrogate))
                        .collect(),
                )
            })
            .collect();
        let dels = self
            .conditions
            .iter()
            .map(|(c, b, r, _)| {
                let mut pts: Vec<(f64, f64)> =
                    b.0.iter().copied().zip(b.1.iter().copied()).collect();
                for x in r {
                    pts.extend(
                        x.del_rainflow
                            .iter()
                            .copied()
                            .zip(x.del_surrogate.iter().copied()),
                    );
                }
                (label(c), pts)
            })
            .collect();
        scatter_png(
            path,
            &[
                ScatterPanel {
                    title: "run-mean max-to-max Delta (band: +-4 pp)",
                    x_label: "Delta from sliding-window rainflow DEL [pp]",
                    y_label: "Delta from the surrogate [pp]",
                    series: deltas,
                    band: 4.0,
                    relative_band: false,
                    identity: true,
                    vlines: vec![],
                },
                ScatterPanel {
                    title: "per-turbine mean DEL (band: +-10 %)",
                    x_label: "rainflow DEL [kNm]",
                    y_label: "surrogate DEL [kNm]",
                    series: dels,
                    band: 0.10,
                    relative_band: true,
                    identity: true,
                    vlines: vec![],
                },
            ],
        )
    }
}
