//! Scatter panels side by side, with a 1:1 line and a band about it (model against
//! reference).

use crate::style::{colour, draw_failed, draw_legend, padded_range, register_font, PlotError};
use plotters::prelude::*;
use std::path::Path;

/// One scatter panel: named point series and, for model-vs-reference checks, a 1:1 line
/// with dashed +-`band` lines about it; red vertical reference lines.
pub struct ScatterPanel<'a> {
    /// Title.
    pub title: &'a str,
    /// x label.
    pub x_label: &'a str,
    /// y label.
    pub y_label: &'a str,
    /// (legend, points) per series.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Half-width of the band about y = x (0: none), in axis units.
    pub band: f64,
    /// The band is relative (y = x (1 +- band)) instead of absolute.
    pub relative_band: bool,
    /// Square axes with the 1:1 line (a model against its reference); false: each axis its
    /// own range, no line.
    pub identity: bool,
    /// (legend, x) vertical lines, drawn red.
    pub vlines: Vec<(String, f64)>,
}

/// Scatter panels side by side (model-vs-reference checks).
pub fn scatter_png(path: &Path, panels: &[ScatterPanel<'_>]) -> Result<(), PlotError> {
    register_font()?;
    let w = 620 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (w, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_failed)?;
    for (area, p) in root
        .split_evenly((1, panels.len().max(1)))
        .iter()
        .zip(panels)
    {
        let xs = p.series.iter().flat_map(|s| s.1.iter().map(|q| q.0));
        let ys = p.series.iter().flat_map(|s| s.1.iter().map(|q| q.1));
        let ((x0, x1), (y0, y1)) = if p.identity {
            let r = padded_range(xs.chain(ys), 0.08);
            (r, r)
        } else {
            (
                padded_range(xs.chain(p.vlines.iter().map(|v| v.1)), 0.08),
                padded_range(ys, 0.08),
            )
        };
        let (lo, hi) = (x0, x1);
        let mut c = ChartBuilder::on(area)
            .caption(p.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_failed)?;
        c.configure_mesh()
            .x_desc(p.x_label)
            .y_desc(p.y_label)
            .draw()
            .map_err(draw_failed)?;
        if p.identity {
            c.draw_series(LineSeries::new([(lo, lo), (hi, hi)], BLACK))
                .map_err(draw_failed)?;
        }
        for (name, x) in &p.vlines {
            c.draw_series(LineSeries::new([(*x, y0), (*x, y1)], RED.stroke_width(2)))
                .map_err(draw_failed)?
                .label(name.as_str())
                .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RED.stroke_width(2)));
        }
        if p.identity && p.band > 0.0 {
            for sgn in [-1.0, 1.0] {
                let line: Vec<(f64, f64)> = (0..=20)
                    .map(|k| {
                        let x = lo + (hi - lo) * k as f64 / 20.0;
                        let y = if p.relative_band {
                            x * (1.0 + sgn * p.band)
                        } else {
                            x + sgn * p.band
                        };
                        (x, y)
                    })
                    .filter(|q| q.1 >= lo && q.1 <= hi)
                    .collect();
                c.draw_series(DashedLineSeries::new(
                    line,
                    6,
                    4,
                    RGBColor(120, 120, 120).into(),
                ))
                .map_err(draw_failed)?;
            }
        }
        for (k, (name, pts)) in p.series.iter().enumerate() {
            let col = colour(k);
            c.draw_series(pts.iter().map(|&q| Circle::new(q, 5, col.filled())))
                .map_err(draw_failed)?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x + 8, y), 5, col.filled()));
        }
        draw_legend(&mut c, SeriesLabelPosition::UpperLeft, 14)?;
    }
    root.present().map_err(draw_failed)?;
    Ok(())
}
