//! Configuration and assembly: the farm's layout, inflow and solver settings, and the models
//! shared by farms with the same config (the wake model's parts, the curves, the
//! added-turbulence field).

use crate::mann::{self, MannParams};
use crate::turbine::{TurbineCurves, ROTOR_DIAMETER_M};
use crate::turbulence_box::{BoxGrid, TurbulenceBox};
use crate::wake::{
    AddedTurbulence, DeficitModel, DeflectionModel, RotorAverage, Superposition, WakeModels,
    WakeParts,
};

/// Farm layout, inflow and solver settings.
#[derive(Clone, Debug, PartialEq)]
pub struct FarmConfig {
    /// Turbine positions in the wind frame (x downwind, y to the left), m.
    pub turbines_xy_m: Vec<(f64, f64)>,
    /// Mean (transport) wind speed at hub height, m/s.
    pub ws_ms: f64,
    /// Ambient turbulence intensity used by the wake model.
    pub ti: f64,
    /// Wind direction, deg (the frame is aligned with it; reported in nacelle directions).
    pub wd_deg: f64,
    /// Simulator step, s.
    pub dt_s: f64,
    /// Particle release spacing, rotor diameters.
    pub particle_spacing_d: f64,
    /// Low-pass cut-off of particle motion: fc = U / (cutoff_d x D).
    pub cutoff_d: f64,
    /// The wake model's parts (deficit, deflection, superposition, added turbulence, rotor
    /// average); the defaults are the paper's set-up.
    pub wake: WakeModels,
    /// Yaw rate limit, deg/s.
    pub yaw_rate_deg_s: f64,
    /// Yaw range, deg.
    pub yaw_limit_deg: f64,
    /// Sector-sensor window, s (10 minutes).
    pub sensor_window_s: f64,
    /// Sample the 60 rotor-sector sensors every step (the DEL surrogate's inputs: nine in ten
    /// of a step's point evaluations). Off, for runs that never read them, the sector inputs
    /// and surrogate estimates are NaN, so a consumer that forgot to turn them on fails loudly
    /// (the trainer refuses non-finite DEL estimates) instead of reading zeros.
    pub sector_sensors: bool,
}

impl FarmConfig {
    /// The paper's case: 3 x SWT-2.3-93 inline at `spacing_d` diameters, 10 m/s, 270 deg, TI 5 %.
    pub fn paper(spacing_d: f64) -> Self {
        FarmConfig {
            turbines_xy_m: Self::inline_row(3, spacing_d),
            ws_ms: 10.0,
            ti: 0.05,
            wd_deg: 270.0,
            dt_s: 1.0,
            particle_spacing_d: 0.2,
            cutoff_d: 4.0,
            wake: WakeModels::default(),
            yaw_rate_deg_s: 0.25,
            yaw_limit_deg: 30.0,
            sensor_window_s: 600.0,
            sector_sensors: true,
        }
    }

    /// `n` turbines in a row along the wind, `spacing_d` rotor diameters apart, the first at
    /// the origin (wind frame, m).
    pub fn inline_row(n: usize, spacing_d: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| (i as f64 * spacing_d * ROTOR_DIAMETER_M, 0.0))
            .collect()
    }

    pub(crate) fn farm_length_m(&self) -> f64 {
        let xs = self.turbines_xy_m.iter().map(|p| p.0);
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        (hi - lo).max(0.0)
    }
}

/// Models shared by farms with the same config: deficit table, curves, added-turbulence field.
pub struct FarmModels {
    /// Deficit model.
    pub deficit: Box<dyn DeficitModel>,
    /// Deflection (self-induced wake motion).
    pub deflection: Box<dyn DeflectionModel>,
    /// Superposition.
    pub superposition: Box<dyn Superposition>,
    /// Added-turbulence scaling (none: the small-scale field is not sampled).
    pub added: Option<Box<dyn AddedTurbulence>>,
    /// Rotor average.
    pub rotor: Box<dyn RotorAverage>,
    /// Power and thrust curves.
    pub curves: TurbineCurves,
    /// Small-scale isotropic field for wake-added turbulence (L = D/16), used at 1 m/s std.
    pub small_scale: TurbulenceBox,
}

impl FarmModels {
    /// The models `cfg.wake` names, for `cfg` (the Ainslie table is built for `cfg.ti`, out
    /// to twice the farm's length plus 4 D).
    pub fn new(cfg: &FarmConfig, seed: u64) -> Self {
        let d = ROTOR_DIAMETER_M;
        let x_max_r = 2.0 * (cfg.farm_length_m() + 4.0 * d) / (0.5 * d);
        Self::from_parts(cfg.wake.build(cfg.ti, x_max_r.max(40.0)), seed)
    }

    /// Models from parts built elsewhere (a library user's own deficit or deflection model,
    /// for instance), with the SWT-2.3-93 curves and the small-scale field of `seed`.
    pub fn from_parts(parts: WakeParts, seed: u64) -> Self {
        let d = ROTOR_DIAMETER_M;
        let grid = BoxGrid {
            nx: 64,
            ny: 64,
            nz: 64,
            dx: d / 32.0,
            dy: d / 32.0,
            dz: d / 32.0,
        };
        let iso = MannParams {
            length_scale_m: d / 16.0,
            gamma: 0.0,
            alpha_eps: 1.0,
        };
        let small_scale = mann::generate(grid, iso, 1.0, 1.0, seed ^ 0x5eed_add7);
        FarmModels {
            deficit: parts.deficit,
            deflection: parts.deflection,
            superposition: parts.superposition,
            added: parts.added_turbulence,
            rotor: parts.rotor_average,
            curves: TurbineCurves::swt23(),
            small_scale,
        }
    }
}
