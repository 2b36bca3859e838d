//! The farm as one set of choices, the same whoever makes it: the trainer's `[env]` table,
//! the `sim` flags and the Python package's keyword arguments all become a [`FarmSpec`];
//! [`FarmSpec::farm_config`] is the only code that turns one into the simulator's
//! [`FarmConfig`], and [`FarmSpec::box_spec`] the only one that names its generated box. A layout that cannot be read is an error, never a fallback;
//! [`box_width_warning`] is the one check for a farm wider than its periodic box.

use super::FarmConfig;
use crate::layout;
use crate::mann::MannParams;
use crate::pool::BoxSpec;
use crate::turbine::ROTOR_DIAMETER_M;
use crate::turbulence_box::BoxGrid;
use crate::validate::InvalidInput;
use crate::wake::WakeModels;
use serde::{Deserialize, Serialize};

/// The layout key that means "an inline row of `n_turbines` at `spacing_d`".
pub const ROW_LAYOUT: &str = "row";

/// Turbines, wind and wake model of one farm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FarmSpec {
    /// [`ROW_LAYOUT`] (an inline row along the wind), a preset (`row3`, `lillgrund`,
    /// `grid<C>x<R>`) or a CSV file of `x_m,y_m` in a fixed frame (x east, y north, m).
    pub layout: String,
    /// Turbines of the row (read only for [`ROW_LAYOUT`]).
    pub n_turbines: usize,
    /// Spacing of the row, rotor diameters (read only for [`ROW_LAYOUT`]).
    pub spacing_d: f64,
    /// Meteorological wind direction, deg (clockwise from north, where the wind comes from);
    /// a fixed-frame layout is turned into the wind frame by it, the row is along the wind.
    pub wd_deg: f64,
    /// Mean wind speed at hub height, m/s.
    pub ws_ms: f64,
    /// Ambient turbulence intensity (fraction).
    pub ti: f64,
    /// Simulator step, s.
    pub dt_s: f64,
    /// Yaw rate limit, deg/s.
    pub yaw_rate_deg_s: f64,
    /// Yaw range +-, deg.
    pub yaw_limit_deg: f64,
    /// The wake model's parts.
    pub wake: WakeModels,
    /// Grid of the Mann box generated for the farm (cells, and spacing in m), when no box
    /// file is given.
    pub box_grid: BoxGrid,
}

impl FarmSpec {
    /// The paper's case: three turbines in a row at 6 D, 10 m/s, TI 5 %, 270 deg, 1 s steps,
    /// 0.25 deg/s within +-30 deg, the paper's wake model.
    pub fn paper() -> Self {
        let p = FarmConfig::paper(6.0);
        FarmSpec {
            layout: ROW_LAYOUT.into(),
            n_turbines: 3,
            spacing_d: 6.0,
            wd_deg: p.wd_deg,
            ws_ms: p.ws_ms,
            ti: p.ti,
            dt_s: p.dt_s,
            yaw_rate_deg_s: p.yaw_rate_deg_s,
            yaw_limit_deg: p.yaw_limit_deg,
            wake: p.wake,
            box_grid: BoxGrid::paper(),
        }
    }

    /// The Mann box generated for this farm: [`FarmSpec::box_grid`], the paper's Mann
    /// parameters (L = 33.6 m, Gamma = 3.9), scaled to the farm's wind speed (m/s) and TI;
    /// also the key of the box cache (`pool`).
    pub fn box_spec(&self) -> BoxSpec {
        BoxSpec {
            grid: self.box_grid,
            mann: MannParams::default(),
            ti: self.ti,
            ws_ms: self.ws_ms,
        }
    }

    /// Turbine positions in the wind frame (x downwind, y to the left), m; an unreadable
    /// layout is an error naming `input` (the flag or key the layout came from).
    pub fn turbines_xy_m(&self, input: &str) -> Result<Vec<(f64, f64)>, InvalidInput> {
        if self.layout == ROW_LAYOUT {
            return Ok(FarmConfig::inline_row(self.n_turbines, self.spacing_d));
        }
        let fixed = layout::load(input, &self.layout)?;
        Ok(layout::to_wind_frame(&fixed, self.wd_deg))
    }

    /// The simulator's config of this farm (the paper's solver settings, sector sensors on).
    pub fn farm_config(&self, input: &str) -> Result<FarmConfig, InvalidInput> {
        let mut f = FarmConfig::paper(self.spacing_d);
        f.turbines_xy_m = self.turbines_xy_m(input)?;
        f.wd_deg = self.wd_deg;
        f.wake = self.wake;
        f.ws_ms = self.ws_ms;
        f.ti = self.ti;
        f.dt_s = self.dt_s;
        f.yaw_rate_deg_s = self.yaw_rate_deg_s;
        f.yaw_limit_deg = self.yaw_limit_deg;
        Ok(f)
    }
}

/// Lateral room a farm needs in a periodic box, m: its span across the wind and one rotor
/// diameter (half a rotor on each side). In a narrower box the outer rotors' discs overlap
/// across the periodic boundary, so they sample copies of the same turbulence.
pub fn box_width_needed_m(turbines_xy_m: &[(f64, f64)]) -> f64 {
    layout::lateral_span_m(turbines_xy_m) + ROTOR_DIAMETER_M
}

/// The warning for a farm wider than its periodic box (`box_width_m`, m), `None` if it fits:
/// the outer turbines would then see copies of the same turbulence.
pub fn box_width_warning(turbines_xy_m: &[(f64, f64)], box_width_m: f64) -> Option<String> {
    let need = box_width_needed_m(turbines_xy_m);
    (need > box_width_m).then(|| {
        format!(
            "the farm spans {:.0} m across the wind but the periodic box is {box_width_m:.0} m \
             wide: turbines farther apart than half the box see copies of the same turbulence \
             (give the box at least {need:.0} m)",
            layout::lateral_span_m(turbines_xy_m)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_row_needs_no_file_and_a_bad_layout_is_an_error() {
        let spec = FarmSpec::paper();
        let f = spec.farm_config("layout").unwrap();
        assert_eq!(f, FarmConfig::paper(6.0));
        let bad = FarmSpec {
            layout: "/nonexistent/layout.csv".into(),
            ..FarmSpec::paper()
        };
        let e = bad.farm_config("env.layout").unwrap_err();
        assert_eq!(e.input, "env.layout");
    }

    #[test]
    fn one_width_check() {
        let row = FarmConfig::inline_row(3, 6.0);
        assert!(box_width_warning(&row, 256.0).is_none());
        let wide = vec![(0.0, 0.0), (0.0, 300.0)];
        let w = box_width_warning(&wide, 256.0).unwrap();
        assert!(w.contains("300 m") && w.contains("393 m"), "{w}");
        // A row has no span: it fits any box wider than one rotor.
        assert!(box_width_warning(&row, 128.0).is_none());
    }
}
