//! The training curves of a run: `metrics.csv` (one row per vector step) drawn as
//! `training.png`.

use crate::error::{IoAt, Result};
use std::path::Path;

/// Plot r_power, r_penalty and Delta from a metrics file, smoothed over 20 vector steps.
pub fn plot_metrics(metrics: &Path, png: &Path) -> Result<()> {
    let text = std::fs::read_to_string(metrics).at(metrics)?;
    let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name);
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').filter_map(|v| v.parse().ok()).collect())
        .filter(|r: &Vec<f64>| r.len() >= 5)
        .collect();
    let smooth = |col: usize| -> Vec<(f64, f64)> {
        (0..rows.len())
            .map(|i| {
                let lo = i.saturating_sub(19);
                (
                    rows[i][0],
                    rows[lo..=i].iter().map(|r| r[col]).sum::<f64>() / (i - lo + 1) as f64,
                )
            })
            .collect()
    };
    let mut panels = vec![
        (
            "r_power (farm power gain over the baseline)",
            "r_power",
            smooth(1),
        ),
        ("r_penalty", "points", smooth(2)),
        ("Delta: max-to-max DEL increase", "points", smooth(4)),
    ];
    // The Lagrangian method's columns, when the run has them: the multiplier, and the
    // measured cost against the cost critics' per-step estimate (both Delta / Delta_max).
    let at = |c: Option<usize>| c.filter(|&c| rows.iter().all(|r| r.len() > c));
    if let (Some(l), Some(c)) = (at(col("lambda")), at(col("cost"))) {
        panels[1] = ("lambda (Lagrange multiplier)", "lambda", smooth(l));
        panels.push((
            "cost Delta / Delta_max (measured, smoothed)",
            "cost",
            smooth(c),
        ));
        if let Some(q) = at(col("cost_q")) {
            panels.push(("cost critics' estimate x (1 - gamma)", "cost", smooth(q)));
        }
    }
    Ok(wakesteer_plot::panels_png(
        png,
        "environment steps",
        &panels,
    )?)
}
