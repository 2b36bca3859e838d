//! A scalar field on a regular grid as a heat map with markers (the hub-height wind over
//! the farm).

use crate::style::{draw_failed, register_font, PlotError};
use plotters::prelude::*;
use std::path::Path;

/// A scalar field on a regular grid (a flow figure: hub-height wind speed over the farm),
/// with markers.
pub struct FieldPanel<'a> {
    /// Title.
    pub title: &'a str,
    /// Cell centres along x (m), increasing.
    pub xs: &'a [f64],
    /// Cell centres along y (m), increasing.
    pub ys: &'a [f64],
    /// Values, `ys.len()` rows of `xs.len()`.
    pub values: &'a [f64],
    /// (lo, hi) of the colour scale; values outside are clamped.
    pub range: (f64, f64),
    /// Marker positions (turbines), m.
    pub markers: &'a [(f64, f64)],
    /// Colour-bar label.
    pub unit: &'a str,
}

/// A field as a heat map (blue slow to yellow fast), markers in black.
pub fn field_png(path: &Path, p: &FieldPanel<'_>) -> Result<(), PlotError> {
    register_font()?;
    let (nx, ny) = (p.xs.len(), p.ys.len());
    if nx < 2 || ny < 2 || p.values.len() != nx * ny {
        return Err(PlotError::Draw(
            "field: grid and values do not match".into(),
        ));
    }
    let (dx, dy) = (p.xs[1] - p.xs[0], p.ys[1] - p.ys[0]);
    let (x0, x1) = (p.xs[0] - 0.5 * dx, p.xs[nx - 1] + 0.5 * dx);
    let (y0, y1) = (p.ys[0] - 0.5 * dy, p.ys[ny - 1] + 0.5 * dy);
    let aspect = ((y1 - y0) / (x1 - x0)).clamp(0.2, 2.0);
    let w = 1100u32;
    let h = (w as f64 * aspect) as u32 + 120;
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_failed)?;
    let mut c = ChartBuilder::on(&root)
        .caption(p.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_failed)?;
    c.configure_mesh()
        .disable_mesh()
        .x_desc("x downwind [m]")
        .y_desc("y [m]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(draw_failed)?;
    let (lo, hi) = p.range;
    let colour = |v: f64| {
        let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
        // Dark blue -> teal -> yellow.
        let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s) as u8;
        if t < 0.5 {
            let s = t / 0.5;
            RGBColor(
                lerp(20.0, 30.0, s),
                lerp(30.0, 150.0, s),
                lerp(120.0, 140.0, s),
            )
        } else {
            let s = (t - 0.5) / 0.5;
            RGBColor(
                lerp(30.0, 250.0, s),
                lerp(150.0, 230.0, s),
                lerp(140.0, 40.0, s),
            )
        }
    };
    c.draw_series((0..ny).flat_map(|j| {
        (0..nx).map(move |i| {
            let (x, y) = (p.xs[i], p.ys[j]);
            Rectangle::new(
                [(x - 0.5 * dx, y - 0.5 * dy), (x + 0.5 * dx, y + 0.5 * dy)],
                colour(p.values[j * nx + i]).filled(),
            )
        })
    }))
    .map_err(draw_failed)?;
    c.draw_series(
        p.markers
            .iter()
            .map(|&(x, y)| Circle::new((x, y), 3, BLACK.filled())),
    )
    .map_err(draw_failed)?;
    root.draw(&Text::new(
        format!("colour: {} from {lo:.1} (blue) to {hi:.1} (yellow)", p.unit),
        (70, h as i32 - 24),
        ("sans-serif", 14),
    ))
    .map_err(draw_failed)?;
    root.present().map_err(draw_failed)?;
    Ok(())
}
