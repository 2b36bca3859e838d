//! What every figure shares: the error type, the font (DejaVu Sans from the system), the
//! colours, legends and padded axis ranges.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::PathBuf;

/// Why a figure could not be drawn.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// No DejaVu Sans on the system.
    #[error("no DejaVuSans.ttf found (apt-get install fonts-dejavu-core)")]
    NoFont,
    /// The font file exists but could not be parsed.
    #[error("{}: not a usable font file", .0.display())]
    BadFont(PathBuf),
    /// plotters failed while drawing or writing the PNG.
    #[error("plotting failed: {0}")]
    Draw(String),
}

pub(crate) fn draw_failed(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Register the system's DejaVu Sans as plotters' "sans-serif" (once).
pub fn register_font() -> Result<(), PlotError> {
    static DONE: std::sync::OnceLock<Result<(), PlotError>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let candidates = [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
        ];
        for c in candidates {
            if let Ok(bytes) = std::fs::read(c) {
                let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                return plotters::style::register_font("sans-serif", FontStyle::Normal, leaked)
                    .map_err(|_| PlotError::BadFont(c.into()));
            }
        }
        Err(PlotError::NoFont)
    })
    .clone()
}

/// Line colours per turbine.
pub fn colour(i: usize) -> RGBColor {
    [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
    ][i % 5]
}

/// The chart type of every panel here.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A legend box in one corner.
pub(crate) fn draw_legend<'a, 'b: 'a>(
    c: &mut Chart<'a, 'b>,
    pos: SeriesLabelPosition,
    size: u32,
) -> Result<(), PlotError> {
    c.configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", size))
        .draw()
        .map_err(draw_failed)
}

/// (min, max) of the finite values, widened by `pad` of the span on each side; a unit
/// range around them when they are empty or all equal.
pub(crate) fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 1.0, lo + 1.0)
    } else {
        (0.0, 1.0)
    };
    let w = pad * (hi - lo);
    (lo - w, hi + w)
}
