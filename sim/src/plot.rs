//! PNG plots of simulated time series (plotters; text in DejaVu Sans from the system).

use plotters::prelude::*;
use std::path::Path;

/// Register the system's DejaVu Sans as plotters' "sans-serif" (once).
pub fn register_font() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let candidates = [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
        ];
        for c in candidates {
            if let Ok(bytes) = std::fs::read(c) {
                let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                return plotters::style::register_font("sans-serif", FontStyle::Normal, leaked)
                    .map_err(|_| "bad font file".to_string());
            }
        }
        Err("no DejaVuSans.ttf found (apt-get install fonts-dejavu-core)".into())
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
pub fn power_yaw_png(path: &Path, series: &[(f64, Vec<f64>, Vec<f64>)]) -> Result<(), String> {
    register_font()?;
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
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
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc("t [s]")
        .y_desc("power [kW]")
        .draw()
        .map_err(|e| e.to_string())?;
    for i in 0..n {
        c.draw_series(LineSeries::new(
            series.iter().map(|s| (s.0, s.1[i])),
            colour(i),
        ))
        .map_err(|e| e.to_string())?
        .label(format!("WT{i}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour(i)));
    }
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(|e| e.to_string())?;
    let mut c = ChartBuilder::on(&bottom)
        .caption("Yaw offset", ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_max, -32.0..32.0)
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc("t [s]")
        .y_desc("yaw [deg]")
        .draw()
        .map_err(|e| e.to_string())?;
    for i in 0..n {
        c.draw_series(LineSeries::new(
            series.iter().map(|s| (s.0, s.2[i])),
            colour(i),
        ))
        .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Stacked line panels sharing one x axis: `(title, y label, points)` per panel.
pub fn panels_png(
    path: &Path,
    x_label: &str,
    panels: &[(&str, &str, Vec<(f64, f64)>)],
) -> Result<(), String> {
    register_font()?;
    let h = 260 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1100, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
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
            .map_err(|e| e.to_string())?;
        c.configure_mesh()
            .x_desc(x_label)
            .y_desc(*y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        c.draw_series(LineSeries::new(pts.iter().cloned(), colour(0)))
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}
