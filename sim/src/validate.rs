//! One validation of the physical inputs, shared by `sim`'s command line and the trainer's
//! config: each check names the input as the caller spells it (`--ti` or `env.ti`), the
//! value and the valid range, so a meaningless value is refused before it costs a 200 MB box
//! or gives a farm with three turbines in one place.

use crate::turbine::{HUB_HEIGHT_M, ROTOR_DIAMETER_M};
use crate::turbulence_box::BoxGrid;
use std::fmt;

/// A physically meaningless input.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct InvalidInput {
    /// The input as the caller names it (`--ti`, `env.ti`).
    pub input: String,
    /// The value given.
    pub value: String,
    /// What is valid, and why.
    pub expected: String,
}

impl fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.input, self.value, self.expected)
    }
}

impl std::error::Error for InvalidInput {}

fn bad(input: &str, value: impl fmt::Display, expected: impl Into<String>) -> InvalidInput {
    InvalidInput {
        input: input.to_string(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// Mean wind speed at hub height, m/s: above 0, at most 30 (the SWT-2.3-93 cuts out at 25).
pub fn wind_speed(input: &str, ws_ms: f64) -> Result<(), InvalidInput> {
    if ws_ms > 0.0 && ws_ms <= 30.0 {
        Ok(())
    } else {
        Err(bad(input, ws_ms, "expected a wind speed in (0, 30] m/s"))
    }
}

/// Turbulence intensity as a fraction: in (0, 0.5]; 5 % is 0.05.
pub fn turbulence_intensity(input: &str, ti: f64) -> Result<(), InvalidInput> {
    if ti > 0.0 && ti <= 0.5 {
        Ok(())
    } else if ti > 0.5 && ti <= 50.0 {
        Err(bad(
            input,
            ti,
            format!(
                "expected a fraction in (0, 0.5]; for {ti} % write {}",
                ti / 100.0
            ),
        ))
    } else {
        Err(bad(
            input,
            ti,
            "expected a fraction in (0, 0.5] (5 % is 0.05)",
        ))
    }
}

/// Turbine spacing along the row, rotor diameters: at least 1 (rotors must not overlap).
pub fn spacing_d(input: &str, spacing_d: f64) -> Result<(), InvalidInput> {
    if spacing_d >= 1.0 && spacing_d.is_finite() {
        Ok(())
    } else {
        Err(bad(
            input,
            spacing_d,
            "expected at least 1 rotor diameter between turbines",
        ))
    }
}

/// Yaw offsets within the actuator's range (the model would clamp them silently).
pub fn yaw_offsets(input: &str, yaw_deg: &[f64], limit_deg: f64) -> Result<(), InvalidInput> {
    // Outside the range, or incomparable (NaN): what `!(y.abs() <= limit_deg)` accepts.
    let outside = |y: &&f64| {
        matches!(
            y.abs().partial_cmp(&limit_deg),
            None | Some(std::cmp::Ordering::Greater)
        )
    };
    match yaw_deg.iter().find(outside) {
        None => Ok(()),
        Some(y) => Err(bad(
            input,
            y,
            format!(
                "expected yaw offsets in [-{limit_deg}, {limit_deg}] deg (the actuator's range)"
            ),
        )),
    }
}

/// A meteorological wind direction, deg, in [0, 360].
pub fn wind_direction(input: &str, wd_deg: f64) -> Result<(), InvalidInput> {
    if (0.0..=360.0).contains(&wd_deg) {
        Ok(())
    } else {
        Err(bad(input, wd_deg, "expected a direction in [0, 360] deg"))
    }
}

/// A positive, finite time, s.
pub fn positive_time(input: &str, t_s: f64) -> Result<(), InvalidInput> {
    if t_s > 0.0 && t_s.is_finite() {
        Ok(())
    } else {
        Err(bad(input, t_s, "expected a positive time in s"))
    }
}

/// A time step that fits its run at least once: `dt_s <= duration_s` (both positive),
/// so a run takes at least one step (`sim run --dt 1e9 --duration 20` would take none).
pub fn step_within(
    dt_input: &str,
    dt_s: f64,
    duration_input: &str,
    duration_s: f64,
) -> Result<(), InvalidInput> {
    positive_time(dt_input, dt_s)?;
    positive_time(duration_input, duration_s)?;
    if dt_s <= duration_s {
        Ok(())
    } else {
        Err(bad(
            dt_input,
            dt_s,
            format!(
                "expected a time step no longer than {duration_input} = {duration_s} s (the run \
                 would take no step)"
            ),
        ))
    }
}

/// A turbulence box grid: at least 2 points and a positive spacing per axis, wide enough
/// for a rotor (`ny dy >= D`) and tall enough for the hub plus a blade (`nz dz >= hub + R`).
pub fn box_grid(grid_input: &str, spacing_input: &str, g: &BoxGrid) -> Result<(), InvalidInput> {
    let dims = format!("{},{},{}", g.nx, g.ny, g.nz);
    if g.nx < 2 || g.ny < 2 || g.nz < 2 {
        return Err(bad(grid_input, dims, "expected at least 2 points per axis"));
    }
    let sp = format!("{},{},{}", g.dx, g.dy, g.dz);
    if !(g.dx > 0.0 && g.dy > 0.0 && g.dz > 0.0 && (g.dx * g.dy * g.dz).is_finite()) {
        return Err(bad(spacing_input, sp, "expected positive spacings in m"));
    }
    let (ly, lz) = (g.ny as f64 * g.dy, g.nz as f64 * g.dz);
    let need_z = HUB_HEIGHT_M + 0.5 * ROTOR_DIAMETER_M;
    if ly < ROTOR_DIAMETER_M || lz < need_z {
        return Err(bad(
            grid_input,
            format!("{dims} at {sp} m ({ly} m wide, {lz} m tall)"),
            format!(
                "expected a box at least {ROTOR_DIAMETER_M} m wide (one rotor) and {need_z} m tall (hub + blade)"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_names_the_input_and_the_range() {
        let e = turbulence_intensity("--ti", 5.0).unwrap_err().to_string();
        assert!(e.contains("--ti = 5") && e.contains("0.05"), "{e}");
        assert!(turbulence_intensity("env.ti", 0.05).is_ok());
        assert!(wind_speed("--ws", -3.0)
            .unwrap_err()
            .to_string()
            .contains("--ws = -3"));
        assert!(spacing_d("--spacing-d", 0.0).is_err());
        assert!(yaw_offsets("--yaw", &[10.0, f64::NAN], 30.0).is_err());
        assert!(yaw_offsets("--yaw", &[95.0], 30.0)
            .unwrap_err()
            .to_string()
            .contains("95"));
        assert!(yaw_offsets("--yaw", &[-30.0, 30.0], 30.0).is_ok());
        let g = |nx, ny, nz, d: f64| BoxGrid {
            nx,
            ny,
            nz,
            dx: d,
            dy: d,
            dz: d,
        };
        assert!(box_grid("--grid", "--spacing", &g(0, 0, 0, 4.0)).is_err());
        assert!(box_grid("--grid", "--spacing", &g(16, 4, 4, 4.0)).is_err());
        assert!(box_grid("--grid", "--spacing", &g(64, 32, 32, 0.0)).is_err());
        assert!(box_grid("--grid", "--spacing", &g(4096, 64, 64, 4.0)).is_ok());
    }

    #[test]
    fn a_time_step_longer_than_the_run_is_refused() {
        assert!(step_within("--dt", 0.1, "--duration", 20.0).is_ok());
        assert!(step_within("--dt", 20.0, "--duration", 20.0).is_ok());
        let e = step_within("--dt", 1e9, "--duration", 20.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--dt = 1000000000") && e.contains("--duration = 20"),
            "{e}"
        );
        assert!(step_within("--dt", f64::NAN, "--duration", 20.0).is_err());
    }
}
