//! PNG plots of simulated time series (plotters; text in DejaVu Sans from the system).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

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

fn draw_failed(e: impl std::fmt::Display) -> PlotError {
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

/// The chart type of every panel here.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A legend box in one corner.
fn draw_legend<'a, 'b: 'a>(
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
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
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

/// One histogram panel: values binned into `bins`, vertical lines (legend, x, colour index;
/// colour 99 is red).
pub struct HistPanel<'a> {
    /// Title.
    pub title: &'a str,
    /// x label.
    pub x_label: &'a str,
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
            .y_desc("fraction of steps")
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
