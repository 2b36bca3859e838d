//! Farm layouts: turbine positions in any fixed frame (x east, y north, metres: UTM, say),
//! from a CSV file (`x_m,y_m`) or a named preset, and their positions in the simulator's wind
//! frame for a meteorological wind direction (the direction the wind comes from, clockwise
//! from north): x downwind, y to the left looking downwind, the most upstream rotor at x = 0
//! and the farm's lateral middle at y = 0 (the box's centre line).
//!
//! Presets: `row3` (the paper's case: three SWT-2.3-93 at 6 D in a west-east row, so that at
//! 270 deg the wind frame is exactly today's inline row) and `lillgrund` (the 48 turbines of
//! the Lillgrund offshore farm, UTM metres, `sim/data/lillgrund_layout.csv`), and
//! `grid<C>x<R>` (C turbines west-east by R rows south-north, 5 D apart both ways: `grid3x3`
//! is nine turbines, three rows of three in the wind at 270 deg).

use crate::farm::FarmConfig;
use crate::validate::InvalidInput;
use std::path::Path;

/// The Lillgrund layout file, embedded.
const LILLGRUND_CSV: &str = include_str!("../data/lillgrund_layout.csv");

/// Positions (x east, y north), m, of a preset, or `None` if there is no such preset.
pub fn preset(name: &str) -> Option<Vec<(f64, f64)>> {
    match name {
        "row3" => Some(FarmConfig::inline_row(3, 6.0)),
        "lillgrund" => parse_csv(LILLGRUND_CSV).ok(),
        _ => grid_preset(name, GRID_SPACING_D),
    }
}

/// Spacing of the `grid<C>x<R>` presets, rotor diameters, both ways.
pub const GRID_SPACING_D: f64 = 5.0;

/// `grid<C>x<R>`: C columns west-east by R rows south-north at `spacing_d` rotor diameters
/// (at most 16 x 16).
fn grid_preset(name: &str, spacing_d: f64) -> Option<Vec<(f64, f64)>> {
    let (c, r) = name.strip_prefix("grid")?.split_once('x')?;
    let (c, r): (usize, usize) = (c.parse().ok()?, r.parse().ok()?);
    if !(1..=16).contains(&c) || !(1..=16).contains(&r) {
        return None;
    }
    let s = spacing_d * crate::turbine::ROTOR_DIAMETER_M;
    Some(
        (0..r)
            .flat_map(|row| (0..c).map(move |col| (col as f64 * s, row as f64 * s)))
            .collect(),
    )
}

/// A layout CSV that is not `x_m,y_m` rows of finite numbers.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LayoutError {
    /// The first line is not `x_m,y_m`.
    #[error("expected the header x_m,y_m, found {0:?}")]
    Header(String),
    /// A row is not two finite numbers.
    #[error("line {line}: expected two numbers x_m,y_m, found {text:?}")]
    Row {
        /// 1-based line number.
        line: usize,
        /// The line as read.
        text: String,
    },
    /// A header and no rows.
    #[error("no turbines")]
    Empty,
}

/// Parse `x_m,y_m` rows (a header line first).
pub fn parse_csv(text: &str) -> Result<Vec<(f64, f64)>, LayoutError> {
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().trim().to_string();
    if header != "x_m,y_m" {
        return Err(LayoutError::Header(header));
    }
    let mut out = Vec::new();
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<&str> = l.split(',').map(str::trim).collect();
        let num = |s: Option<&&str>| {
            s.and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
        };
        match (v.len(), num(v.first()), num(v.get(1))) {
            (2, Some(x), Some(y)) => out.push((x, y)),
            _ => {
                return Err(LayoutError::Row {
                    line: k + 2,
                    text: l.to_string(),
                })
            }
        }
    }
    if out.is_empty() {
        return Err(LayoutError::Empty);
    }
    Ok(out)
}

/// A preset name or a CSV file; the error names `input` (the flag or key).
pub fn load(input: &str, spec: &str) -> Result<Vec<(f64, f64)>, InvalidInput> {
    if let Some(p) = preset(spec) {
        return Ok(p);
    }
    let text = std::fs::read_to_string(Path::new(spec)).map_err(|e| InvalidInput {
        input: input.into(),
        value: spec.into(),
        expected: format!(
            "a preset (row3, lillgrund, grid<C>x<R>) or a readable x_m,y_m CSV file ({e})"
        ),
    })?;
    parse_csv(&text).map_err(|e| InvalidInput {
        input: input.into(),
        value: spec.into(),
        expected: e.to_string(),
    })
}

/// (cos, sin) of an angle in degrees, exact at multiples of 90 deg (so 270 deg gives the
/// row's own coordinates bit for bit).
fn cos_sin_deg(deg: f64) -> (f64, f64) {
    let q = deg.rem_euclid(360.0);
    if q == 0.0 {
        (1.0, 0.0)
    } else if q == 90.0 {
        (0.0, 1.0)
    } else if q == 180.0 {
        (-1.0, 0.0)
    } else if q == 270.0 {
        (0.0, -1.0)
    } else {
        (q.to_radians().cos(), q.to_radians().sin())
    }
}

/// Fixed-frame positions in the wind frame for wind from `wd_deg`.
pub fn to_wind_frame(fixed: &[(f64, f64)], wd_deg: f64) -> Vec<(f64, f64)> {
    let (c, s) = cos_sin_deg(wd_deg);
    // Downwind unit vector (east, north) = (-sin wd, -cos wd); left of it = (cos wd, -sin wd).
    let (dx, dy) = (-s, -c);
    let (lx, ly) = (c, -s);
    let rot: Vec<(f64, f64)> = fixed
        .iter()
        .map(|&(e, n)| (e * dx + n * dy, e * lx + n * ly))
        .collect();
    let x0 = rot.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let (ylo, yhi) = rot
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let ymid = 0.5 * (ylo + yhi);
    rot.iter().map(|&(x, y)| (x - x0, y - ymid)).collect()
}

/// Lateral extent of wind-frame positions, m.
pub fn lateral_span_m(wind_frame: &[(f64, f64)]) -> f64 {
    let (lo, hi) = wind_frame
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    (hi - lo).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row3_at_270_is_the_inline_row_bit_for_bit() {
        let w = to_wind_frame(&preset("row3").unwrap(), 270.0);
        assert_eq!(w, FarmConfig::inline_row(3, 6.0));
    }

    #[test]
    fn grid_presets_are_rows_of_columns_at_five_diameters() {
        let g = preset("grid3x2").unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g[1], (5.0 * 93.0, 0.0));
        assert_eq!(g[3], (0.0, 5.0 * 93.0));
        assert!(preset("grid0x3").is_none());
        assert!(preset("gridAx3").is_none());
        assert!(preset("grid17x1").is_none());
        // At 270 deg the columns are along the wind: three turbines at x = 0.
        let w = to_wind_frame(&preset("grid3x3").unwrap(), 270.0);
        assert_eq!(w.iter().filter(|p| p.0 == 0.0).count(), 3);
    }

    #[test]
    fn the_wind_frame_puts_the_upstream_rotor_first() {
        // A north-south pair, wind from the north (0 deg): the northern turbine is upstream.
        let w = to_wind_frame(&[(0.0, 500.0), (0.0, 0.0)], 0.0);
        assert_eq!(w, vec![(0.0, 0.0), (500.0, 0.0)]);
        // Wind from the east: the eastern one is upstream; a turbine north of the row is to
        // the right looking downwind (west), so at negative y.
        let w = to_wind_frame(&[(0.0, 0.0), (500.0, 0.0), (250.0, 100.0)], 90.0);
        assert_eq!(w[1].0, 0.0);
        assert!(w[2].1 < w[0].1);
        // Rotations keep distances.
        let f = preset("lillgrund").unwrap();
        assert_eq!(f.len(), 48);
        let w = to_wind_frame(&f, 222.0);
        let d = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
        assert!((d(f[0], f[7]) - d(w[0], w[7])).abs() < 1e-6);
        assert!(w.iter().all(|p| p.0 >= 0.0));
    }

    #[test]
    fn bad_layouts_are_named_errors() {
        assert!(load("--layout", "nowhere.csv")
            .unwrap_err()
            .to_string()
            .contains("--layout"));
        assert!(parse_csv("x,y\n1,2").is_err());
        assert!(matches!(
            parse_csv("x_m,y_m\n1,two"),
            Err(LayoutError::Row { line: 2, .. })
        ));
        assert_eq!(parse_csv("x_m,y_m\n"), Err(LayoutError::Empty));
    }
}
