//! Histogram panels side by side, with vertical reference lines.

use crate::style::{colour, draw_failed, draw_legend, padded_range, register_font, PlotError};
use plotters::prelude::*;
use std::path::Path;

/// One histogram panel: values binned into `bins`, vertical lines (legend, x, colour index;
/// colour 99 is red).
pub struct HistPanel<'a> {
    /// Title.
    pub title: &'a str,
    /// x label.
    pub x_label: &'a str,
    /// y label (what one value is: "fraction of steps", "fraction of boxes").
    pub y_label: &'a str,
    /// Values.
    pub values: Vec<f64>,
    /// Bins.
    pub bins: usize,
    /// (legend, x, colour index) vertical lines.
    pub vlines: Vec<(String, f64, usize)>,
}

/// Histogram panels side by side.
pub fn histogram_png(path: &Path, panels: &[HistPanel<'_>]) -> Result<(), PlotError> {
    register_font()?;
    let w = 620 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (w, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_failed)?;
    for (area, p) in root
        .split_evenly((1, panels.len().max(1)))
        .iter()
        .zip(panels)
    {
        let xs = p.values.iter().copied().chain(p.vlines.iter().map(|v| v.1));
        let (lo, hi) = padded_range(xs, 0.0);
        let bins = p.bins.max(1);
        let width = (hi - lo) / bins as f64;
        let mut counts = vec![0usize; bins];
        for &v in &p.values {
            let k = (((v - lo) / width) as usize).min(bins - 1);
            counts[k] += 1;
        }
        let n = p.values.len().max(1) as f64;
        let top = counts.iter().copied().max().unwrap_or(1) as f64 / n * 1.1;
        let mut c = ChartBuilder::on(area)
            .caption(p.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(lo..hi, 0.0..top.max(1e-6))
            .map_err(draw_failed)?;
        c.configure_mesh()
            .x_desc(p.x_label)
            .y_desc(p.y_label)
            .draw()
            .map_err(draw_failed)?;
        c.draw_series(counts.iter().enumerate().map(|(k, &cnt)| {
            let a = lo + k as f64 * width;
            Rectangle::new(
                [(a, 0.0), (a + width, cnt as f64 / n)],
                colour(0).mix(0.6).filled(),
            )
        }))
        .map_err(draw_failed)?;
        for (name, x, k) in &p.vlines {
            let col = if *k == 99 { RED } else { colour(*k) };
            c.draw_series(LineSeries::new([(*x, 0.0), (*x, top)], col.stroke_width(2)))
                .map_err(draw_failed)?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], col.stroke_width(2)));
        }
        draw_legend(&mut c, SeriesLabelPosition::UpperRight, 13)?;
    }
    root.present().map_err(draw_failed)?;
    Ok(())
}
