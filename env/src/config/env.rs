//! `[env]`: the farm, the wind, the control interval, the yaw limits, the reward's DEL limit
//! and estimator, and the pool of turbulence boxes the environment runs in.

use super::{is_zero, Error, Result};
use serde::{Deserialize, Serialize};

/// How an action in [-1, 1] becomes a yaw command: the runtime's own enum (`"setpoint"` or
/// `"yaw_change"` in the config), so the environment and the turbine share one mapping.
pub use wakesteer_export::runtime::blob::ActionMode;

/// The DEL-increase limit: a number of percent points or `"none"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DeltaMax {
    /// Percent points.
    Pct(f64),
    /// The string "none": unconstrained.
    Named(DeltaMaxName),
}

/// `"none"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaMaxName {
    /// Unconstrained.
    None,
}

impl DeltaMax {
    /// The limit in percent points, `None` if unconstrained.
    pub fn pct(&self) -> Option<f64> {
        match self {
            DeltaMax::Pct(p) => Some(*p),
            DeltaMax::Named(_) => None,
        }
    }

    /// Parse a CLI value: a number or "none" (also `str::parse`, so clap parses
    /// `--delta-max` into a `DeltaMax` directly).
    pub fn parse(s: &str) -> Result<Self> {
        if s.eq_ignore_ascii_case("none") {
            Ok(DeltaMax::Named(DeltaMaxName::None))
        } else {
            s.parse::<f64>().map(DeltaMax::Pct).map_err(|_| {
                Error::Usage(format!("--delta-max: '{s}' is neither a number nor 'none'"))
            })
        }
    }
}

impl std::str::FromStr for DeltaMax {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        DeltaMax::parse(s)
    }
}

/// Where the reward's DEL (and so Delta) comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DelEstimator {
    /// The sector-averaged neural surrogate (the paper's choice; about 1 us per turbine).
    Surrogate,
    /// 10-minute sliding-window rainflow DEL of the simulated blade-root flapwise moment of
    /// every turbine of both farms (the paper's Fig. 4a estimator, in the loop).
    Rainflow,
}

/// The environment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Turbines inline along the wind.
    pub n_turbines: usize,
    /// Spacing, rotor diameters.
    pub spacing_d: f64,
    /// Mean wind speed, m/s.
    pub ws_ms: f64,
    /// Turbulence intensity.
    pub ti: f64,
    /// Control interval, s.
    pub control_interval_s: f64,
    /// Simulator step, s.
    pub sim_dt_s: f64,
    /// Yaw range +-, deg.
    pub yaw_limit_deg: f64,
    /// Yaw rate, deg/s.
    pub yaw_rate_deg_s: f64,
    /// Action mode.
    pub action_mode: ActionMode,
    /// Sliding-mean window of the observation, control steps.
    pub window_len: usize,
    /// DEL-increase limit.
    pub delta_max: DeltaMax,
    /// DEL surrogate file.
    pub surrogate: String,
    /// Parallel environments.
    pub n_env: usize,
    /// Mann boxes in the pool.
    pub box_pool: usize,
    /// First seed of the pool.
    pub box_seed: u64,
    /// Box grid nx, ny, nz.
    pub box_grid: [usize; 3],
    /// Box spacing dx, dy, dz, m.
    pub box_spacing_m: [f64; 3],
    /// Box cache folder.
    pub box_cache: String,
    /// Reset all yaw offsets to 0 every this many control steps of each environment.
    pub reset_interval: usize,
    /// Control steps at zero yaw that fill the observation windows before an episode's first
    /// action, after the developed-flow spin-up (`docs/trainer.md`).
    pub warmup_steps: usize,
    /// The reward's DEL estimator.
    pub del_estimator: DelEstimator,
    /// Layout: `"row"` (an inline row of `n_turbines` at `spacing_d`), a preset (`"row3"`,
    /// `"lillgrund"`) or a CSV file of `x_m,y_m` in a fixed frame; its turbine count must be
    /// `n_turbines`.
    pub layout: String,
    /// Meteorological wind direction, deg (the layout is turned into the wind frame).
    pub wd_deg: f64,
    /// The wake model's parts (`[env.wake]`: deficit, deflection, superposition,
    /// added_turbulence, rotor_average; defaults: the paper's set-up).
    pub wake: wakesteer_sim::WakeModels,
    /// Yaw dead band, deg: the commanded offset only starts to move when the policy's target
    /// differs from it by more than this, then moves at the rate limit until it reaches the
    /// target (the runtime's dead band with hysteresis; written into the blob header, so the
    /// turbine does what training saw). 0: none, the paper's set-up.
    #[serde(skip_serializing_if = "is_zero")]
    pub yaw_deadband_deg: f64,
    /// Yaw dead band of the unconstrained agents (`delta_max = "none"`), deg; unset: the same
    /// as `yaw_deadband_deg`. Unconstrained agents hold 20-30 deg offsets, where the wake's
    /// meandering moves their targets by more than a band sized for the constrained agents'
    /// few degrees (reports/paper: 4 deg kept the constrained representatives within the
    /// owner's caps, the unconstrained one needed 8 at commissioning). Training with the
    /// wider band cost 10 points of gain there (reports/pilots/unconstrained-wide-band).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deadband_unconstrained_deg: Option<f64>,
}

impl EnvConfig {
    /// The dead band this config's agents run with, deg: `yaw_deadband_unconstrained_deg`
    /// when they are unconstrained and it is set, `yaw_deadband_deg` otherwise.
    pub fn effective_yaw_deadband_deg(&self) -> f64 {
        match (self.delta_max.pct(), self.yaw_deadband_unconstrained_deg) {
            (None, Some(band)) => band,
            _ => self.yaw_deadband_deg,
        }
    }
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            n_turbines: 3,
            spacing_d: 6.0,
            ws_ms: 10.0,
            ti: 0.05,
            control_interval_s: 10.0,
            sim_dt_s: 1.0,
            yaw_limit_deg: 30.0,
            yaw_rate_deg_s: 0.25,
            action_mode: ActionMode::Setpoint,
            window_len: 30,
            delta_max: DeltaMax::Pct(20.0),
            surrogate: "sim/data/del_surrogate.bin".into(),
            n_env: 15,
            box_pool: 60,
            box_seed: 1,
            box_grid: [4096, 64, 64],
            box_spacing_m: [12276.0 / 4096.0, 4.0, 4.0],
            box_cache: "boxes".into(),
            reset_interval: 1000,
            warmup_steps: 30,
            del_estimator: DelEstimator::Surrogate,
            layout: "row".into(),
            wd_deg: 270.0,
            wake: wakesteer_sim::WakeModels::default(),
            yaw_deadband_deg: 0.0,
            yaw_deadband_unconstrained_deg: None,
        }
    }
}
