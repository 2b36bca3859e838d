//! Stacked line panels with legends, reference lines and a shaded x range (evaluation
//! and study figures).

use crate::style::{colour, draw_failed, draw_legend, padded_range, register_font, PlotError};
use plotters::prelude::*;
use std::path::Path;

/// A named line: (legend, colour index, dashed, points).
pub type NamedLine = (String, usize, bool, Vec<(f64, f64)>);

/// One line panel: named series (colour index, dashed?), horizontal reference lines and a
/// shaded x range (the analysis region).
pub struct LinePanel<'a> {
    /// Title.
    pub title: &'a str,
    /// y label.
    pub y_label: &'a str,
    /// The lines.
    pub series: Vec<NamedLine>,
    /// (legend, y) horizontal lines, drawn red.
    pub hlines: Vec<(String, f64)>,
    /// Shaded x range.
    pub shade: Option<(f64, f64)>,
}

/// Stacked line panels with legends, sharing one x label.
pub fn line_panels_png(
    path: &Path,
    x_label: &str,
    panels: &[LinePanel<'_>],
) -> Result<(), PlotError> {
    register_font()?;
    let h = 280 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1200, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_failed)?;
    for (area, p) in root
        .split_evenly((panels.len().max(1), 1))
        .iter()
        .zip(panels)
    {
        let xs = p.series.iter().flat_map(|s| s.3.iter().map(|q| q.0));
        let (x0, x1) = padded_range(xs, 0.0);
        let ys = p
            .series
            .iter()
            .flat_map(|s| s.3.iter().map(|q| q.1))
            .chain(p.hlines.iter().map(|h| h.1));
        let (lo, hi) = padded_range(ys, 0.06);
        let mut c = ChartBuilder::on(area)
            .caption(p.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(draw_failed)?;
        c.configure_mesh()
            .x_desc(x_label)
            .y_desc(p.y_label)
            .draw()
            .map_err(draw_failed)?;
        if let Some((a, b)) = p.shade {
            c.draw_series(std::iter::once(Rectangle::new(
                [(a.max(x0), lo), (b.min(x1), hi)],
                RGBColor(230, 230, 230).filled(),
            )))
            .map_err(draw_failed)?;
        }
        for (name, k, dashed, pts) in &p.series {
            let col = colour(*k);
            let legend = move |(x, y): (i32, i32)| PathElement::new([(x, y), (x + 18, y)], col);
            if *dashed {
                c.draw_series(DashedLineSeries::new(pts.iter().cloned(), 5, 4, col.into()))
                    .map_err(draw_failed)?
                    .label(name.as_str())
                    .legend(legend);
            } else {
                c.draw_series(LineSeries::new(pts.iter().cloned(), col))
                    .map_err(draw_failed)?
                    .label(name.as_str())
                    .legend(legend);
            }
        }
        for (name, y) in &p.hlines {
            c.draw_series(LineSeries::new([(x0, *y), (x1, *y)], RED.stroke_width(2)))
                .map_err(draw_failed)?
                .label(name.as_str())
                .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RED.stroke_width(2)));
        }
        draw_legend(&mut c, SeriesLabelPosition::UpperRight, 13)?;
    }
    root.present().map_err(draw_failed)?;
    Ok(())
}
