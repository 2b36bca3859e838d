//! Time series of a farm run: power and yaw per turbine, and stacked line panels on one
//! x axis (training curves).

use crate::style::{colour, draw_failed, register_font, PlotError};
use plotters::prelude::*;
use std::path::Path;

/// Power (top) and yaw offset (bottom) per turbine against time.
pub fn power_yaw_png(path: &Path, series: &[(f64, Vec<f64>, Vec<f64>)]) -> Result<(), PlotError> {
    register_font()?;
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_failed)?;
    let (top, bottom) = root.split_vertically(420);
    let t_max = series.last().map_or(1.0, |s| s.0);
    let n = series.first().map_or(0, |s| s.1.len());
    let p_max = series
        .iter()
        .flat_map(|s| s.1.iter().cloned())
        .fold(0.0f64, f64::max)
        .max(100.0)
        * 1.05;
    let mut c = ChartBuilder::on(&top)
        .caption("Power per turbine", ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_max, 0.0..p_max)
        .map_err(draw_failed)?;
    c.configure_mesh()
        .x_desc("t [s]")
        .y_desc("power [kW]")
        .draw()
        .map_err(draw_failed)?;
    for i in 0..n {
        c.draw_series(LineSeries::new(
            series.iter().map(|s| (s.0, s.1[i])),
            colour(i),
        ))
        .map_err(draw_failed)?
        .label(format!("WT{i}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour(i)));
    }
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(draw_failed)?;
    let mut c = ChartBuilder::on(&bottom)
        .caption("Yaw offset", ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_max, -32.0..32.0)
        .map_err(draw_failed)?;
    c.configure_mesh()
        .x_desc("t [s]")
        .y_desc("yaw [deg]")
        .draw()
        .map_err(draw_failed)?;
    for i in 0..n {
        c.draw_series(LineSeries::new(
            series.iter().map(|s| (s.0, s.2[i])),
            colour(i),
        ))
        .map_err(draw_failed)?;
    }
    root.present().map_err(draw_failed)?;
    Ok(())
}

/// One panel of [`panels_png`]: `(title, y label, points)`.
pub type Panel<'a> = (&'a str, &'a str, Vec<(f64, f64)>);

/// Stacked line panels sharing one x axis: `(title, y label, points)` per panel.
pub fn panels_png(path: &Path, x_label: &str, panels: &[Panel<'_>]) -> Result<(), PlotError> {
    register_font()?;
    let h = 260 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1100, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_failed)?;
    for (area, (title, y_label, pts)) in root
        .split_evenly((panels.len().max(1), 1))
        .iter()
        .zip(panels)
    {
        let x_max = pts.iter().map(|p| p.0).fold(1.0f64, f64::max);
        let (lo, hi) = pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0)
        };
        let pad = 0.05 * (hi - lo);
        let mut c = ChartBuilder::on(area)
            .caption(*title, ("sans-serif", 20))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))
            .map_err(draw_failed)?;
        c.configure_mesh()
            .x_desc(x_label)
            .y_desc(*y_label)
            .draw()
            .map_err(draw_failed)?;
        c.draw_series(LineSeries::new(pts.iter().cloned(), colour(0)))
            .map_err(draw_failed)?;
    }
    root.present().map_err(draw_failed)?;
    Ok(())
}
