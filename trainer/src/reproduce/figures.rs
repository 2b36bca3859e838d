//! The report's figures (`<out>/figures/`, plotters through `wakesteer_plot`) and the
//! representatives' blobs (`<out>/policies/`): training curves, farm power and yaw of the
//! representatives, static settings against learned policies, the evaluations' own DEL
//! figures copied per Delta_max, and the Lagrange multiplier's trajectory per Delta_max.

use super::results::{binned, eval_series, Report};
use crate::error::{IoAt, Result};
use wakesteer_plot::{line_panels_png, scatter_png, LinePanel, NamedLine, ScatterPanel};

/// Bins of the training figure.
pub const BINS: usize = 60;

/// The file name of a Delta_max's multiplier figure.
pub fn lambda_png(label: &str) -> String {
    format!("lambda_dmax-{label}.png")
}

/// Write every figure and copy the representatives' blobs.
pub fn write_all(rep: &Report) -> Result<()> {
    let figs = rep.out.join("figures");
    let pols = rep.out.join("policies");
    std::fs::create_dir_all(&figs).at(&figs)?;
    std::fs::create_dir_all(&pols).at(&pols)?;
    training(rep)?;
    representatives(rep)?;
    static_vs_learned(rep)?;
    lambda(rep)?;
    for g in &rep.groups {
        let r = rep.rep(g);
        let blob = rep.run_dir(r).join("policy.bin");
        std::fs::copy(&blob, pols.join(format!("dmax-{}.bin", g.label))).at(&blob)?;
    }
    Ok(())
}

/// r_power and r_penalty against environment steps, binned, mean and seed range per
/// Delta_max.
fn training(rep: &Report) -> Result<()> {
    let total = rep.total_steps;
    let mut power_lines: Vec<NamedLine> = Vec::new();
    let mut penalty_lines: Vec<NamedLine> = Vec::new();
    for (k, g) in rep.groups.iter().enumerate() {
        for (lines, pick) in [(&mut power_lines, 1usize), (&mut penalty_lines, 2usize)] {
            let per_seed: Vec<Vec<Option<f64>>> = rep
                .runs_of(g)
                .map(|r| {
                    let v: Vec<(f64, f64)> = r
                        .curve
                        .iter()
                        .map(|x| (x.0, if pick == 1 { x.1 } else { x.2 }))
                        .collect();
                    binned(&v, total, BINS)
                })
                .collect();
            let (mut mean, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new());
            for b in 0..BINS {
                let vals: Vec<f64> = per_seed.iter().filter_map(|s| s[b]).collect();
                if vals.is_empty() {
                    continue;
                }
                let x = (b as f64 + 0.5) * total / BINS as f64;
                mean.push((x, vals.iter().sum::<f64>() / vals.len() as f64));
                lo.push((x, vals.iter().cloned().fold(f64::INFINITY, f64::min)));
                hi.push((x, vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max)));
            }
            lines.push((
                format!("Delta_max {}: mean of {} seeds", g.label, g.runs.len()),
                k,
                false,
                mean,
            ));
            if g.runs.len() > 1 {
                lines.push((
                    format!("Delta_max {}: seed min / max", g.label),
                    k,
                    true,
                    lo,
                ));
                lines.push((String::new(), k, true, hi));
            }
        }
    }
    Ok(line_panels_png(
        &rep.out.join("figures/training.png"),
        "cumulative environment steps",
        &[
            LinePanel {
                title: "r_power (farm power gain over the baseline), binned",
                y_label: "r_power",
                series: power_lines,
                hlines: vec![],
                shade: None,
            },
            LinePanel {
                title: "r_penalty, binned",
                y_label: "r_penalty",
                series: penalty_lines,
                hlines: vec![],
                shade: None,
            },
        ],
    )?)
}

/// Farm power and yaw of each representative on the evaluation box, and its evaluation's
/// DEL figures copied as `del_*_dmax-<d>.png`.
fn representatives(rep: &Report) -> Result<()> {
    let figs = rep.out.join("figures");
    let titles: Vec<(String, String)> = rep
        .groups
        .iter()
        .map(|g| {
            let s = rep.rep(g).spec.seed;
            (
                format!("Delta_max {}: farm power, representative seed {s}", g.label),
                format!(
                    "Delta_max {}: commanded yaw, representative seed {s}",
                    g.label
                ),
            )
        })
        .collect();
    let (mut power_panels, mut yaw_panels) = (Vec::new(), Vec::new());
    for (g, (tp, ty)) in rep.groups.iter().zip(&titles) {
        let r = rep.rep(g);
        let ed = rep.study.eval_dir(&rep.run_dir(r));
        let (t, pa, pb, yaw) = eval_series(&ed, r.eval.mean_yaw_deg.len())?;
        let mw = |v: &[f64]| -> Vec<(f64, f64)> {
            t.iter().zip(v).map(|(&a, &b)| (a, b / 1000.0)).collect()
        };
        let shade = Some((rep.study.analysis_from_s, t.last().copied().unwrap_or(0.0)));
        power_panels.push(LinePanel {
            title: tp,
            y_label: "farm power [MW]",
            series: vec![
                ("agents".into(), 0, false, mw(&pa)),
                ("greedy baseline".into(), 1, true, mw(&pb)),
            ],
            hlines: vec![],
            shade,
        });
        yaw_panels.push(LinePanel {
            title: ty,
            y_label: "yaw offset [deg]",
            series: yaw
                .iter()
                .enumerate()
                .map(|(i, y)| {
                    (
                        format!("WT{i}"),
                        i,
                        false,
                        t.iter().copied().zip(y.iter().copied()).collect(),
                    )
                })
                .collect(),
            hlines: vec![],
            shade,
        });
        for f in ["del_timeseries", "del_histogram"] {
            let src = ed.join(format!("{f}.png"));
            if src.exists() {
                std::fs::copy(&src, figs.join(format!("{f}_dmax-{}.png", g.label))).at(&src)?;
            }
        }
    }
    line_panels_png(&figs.join("power.png"), "time [s]", &power_panels)?;
    line_panels_png(&figs.join("yaw.png"), "time [s]", &yaw_panels)?;
    Ok(())
}

/// Power gain against rainflow Delta for every static setting and every learned policy.
fn static_vs_learned(rep: &Report) -> Result<()> {
    if rep.static_pts.is_empty() {
        return Ok(());
    }
    let mut series = vec![(
        "static yaw settings".to_string(),
        rep.static_pts
            .iter()
            .map(|p| (p.delta_rainflow_pct, 100.0 * p.power_gain))
            .collect(),
    )];
    for g in &rep.groups {
        series.push((
            format!("learned, Delta_max {}", g.label),
            rep.runs_of(g)
                .map(|r| (r.eval.rainflow.delta_pct_mean, 100.0 * r.eval.power_gain))
                .collect(),
        ));
    }
    Ok(scatter_png(
        &rep.out.join("figures/static_vs_learned.png"),
        &[ScatterPanel {
            title: "power gain against rainflow Delta: static settings and learned policies",
            x_label: "mean max-to-max Delta, rainflow [pp]",
            y_label: "farm power gain [%]",
            series,
            band: 0.0,
            relative_band: false,
            identity: false,
            vlines: rep
                .study
                .delta_max
                .iter()
                .filter_map(|d| d.pct().map(|l| (format!("Delta_max {l} pp"), l)))
                .collect(),
        }],
    )?)
}

/// Every finite point of `ys` against `xs`.
fn finite(xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    xs.iter()
        .zip(ys)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(&x, &y)| (x, y))
        .collect()
}

/// Per Delta_max whose runs logged a multiplier: lambda against environment steps for every
/// run, and the measured cost against the critics' estimate.
fn lambda(rep: &Report) -> Result<()> {
    for g in &rep.groups {
        let traced: Vec<_> = rep
            .runs_of(g)
            .filter_map(|r| r.lambda.as_ref().map(|l| (r.spec.seed, l)))
            .collect();
        if traced.is_empty() {
            continue;
        }
        let (mut lam, mut cost) = (Vec::new(), Vec::new());
        for (k, (seed, l)) in traced.iter().enumerate() {
            lam.push((format!("seed {seed}"), k, false, finite(&l.step, &l.lambda)));
            cost.push((
                format!("seed {seed}: measured cost"),
                k,
                false,
                finite(&l.step, &l.cost),
            ));
            cost.push((
                format!("seed {seed}: critics' estimate cost_q"),
                k,
                true,
                finite(&l.step, &l.cost_q),
            ));
        }
        cost.retain(|s| !s.3.is_empty());
        let t1 = format!("Delta_max {}: Lagrange multiplier lambda", g.label);
        let t2 = format!(
            "Delta_max {}: constraint cost, measured (solid) and the critics' estimate (dashed)",
            g.label
        );
        line_panels_png(
            &rep.out.join("figures").join(lambda_png(&g.label)),
            "cumulative environment steps",
            &[
                LinePanel {
                    title: &t1,
                    y_label: "lambda",
                    series: lam,
                    hlines: vec![],
                    shade: None,
                },
                LinePanel {
                    title: &t2,
                    y_label: "cost",
                    series: cost,
                    hlines: vec![],
                    shade: None,
                },
            ],
        )?;
    }
    Ok(())
}
