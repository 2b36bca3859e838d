//! The Dynamic Wake Meandering farm: frozen turbulence advected at the mean speed, wake
//! particles released by each rotor every `particle_spacing_d` diameters, moved by the
//! low-pass-filtered ambient turbulence plus their self-induced (deflecting) motion, each
//! carrying its rotor's thrust, wind speed and yaw at release. The deficit at a point is
//! interpolated between the two particles that bracket its x, centred on the interpolated wake
//! centre. Turbines see the rotor average of ambient turbulence minus the superposed
//! deficits plus wake-added turbulence.
//!
//! Two farms can share one box (`Arc<TurbulenceBox>`) and one set of models
//! (`Arc<FarmModels>`) and be stepped in lock-step (agents' farm and baseline farm).

//!
//! Files: `config.rs` (settings and the shared models), `wake_field.rs` (particles and the
//! flow at a point), `turbines.rs` (turbine state, sensors, yaw commands, DEL estimates);
//! this file holds the farm itself and its time step.

mod config;
pub mod spec;
mod turbines;
mod wake_field;

pub use config::{FarmConfig, FarmModels};
pub use spec::{box_width_warning, FarmSpec};
pub use turbines::TurbineState;

use crate::sensors::{sector_points, SectorSensors, SlidingMean};
use crate::turbine::YawActuator;
use crate::turbulence_box::TurbulenceBox;
use std::collections::VecDeque;
use std::sync::Arc;
use wake_field::Particle;
pub use wake_field::{RotorWakes, WakeCrossing};

/// One simulated farm (`Clone` copies the flow state and shares the box and the models: a
/// developed farm can be cached and restarted from).
#[derive(Clone)]
pub struct Farm {
    cfg: FarmConfig,
    turb: Arc<TurbulenceBox>,
    models: Arc<FarmModels>,
    t_s: f64,
    turbines: Vec<TurbineState>,
    rings: Vec<VecDeque<Particle>>,
    sensors: Vec<SectorSensors>,
    sensor_pts: Vec<(f64, f64)>,
    yaw_windows: Vec<SlidingMean>,
    small_std: f64,
    wakes_arrived_at_s: Option<f64>,
    /// Reused by each step's rotor evaluations (no allocation per step).
    wake_buf: RotorWakes,
}

impl Farm {
    /// A farm on `turb` (shared, not copied) with `models` (shared).
    pub fn new(cfg: FarmConfig, turb: Arc<TurbulenceBox>, models: Arc<FarmModels>) -> Self {
        let turbines = cfg
            .turbines_xy_m
            .iter()
            .map(|&(x, y)| TurbineState {
                x_m: x,
                y_m: y,
                actuator: YawActuator {
                    rate_deg_s: cfg.yaw_rate_deg_s,
                    min_deg: -cfg.yaw_limit_deg,
                    max_deg: cfg.yaw_limit_deg,
                    ..YawActuator::default()
                },
                rotor_ws_ms: cfg.ws_ms,
                power_kw: 0.0,
                ct: 0.0,
                nacelle_ws_ms: cfg.ws_ms,
                nacelle_wd_deg: cfg.wd_deg,
                vy_f: 0.0,
                vz_f: 0.0,
            })
            .collect::<Vec<_>>();
        let n = turbines.len();
        let window = (cfg.sensor_window_s / cfg.dt_s).round() as usize;
        let small_std = models.small_scale.std()[0].max(1e-12);
        let mut farm = Farm {
            rings: vec![VecDeque::new(); n],
            sensors: vec![SectorSensors::new(window); n],
            sensor_pts: sector_points(),
            yaw_windows: vec![SlidingMean::new(window); n],
            wakes_arrived_at_s: None,
            wake_buf: Vec::new(),
            cfg,
            turb,
            models,
            t_s: 0.0,
            turbines,
            small_std,
        };
        farm.update_turbines();
        farm.check_wake_arrival();
        farm
    }

    /// When every upstream turbine's first wake particle had passed the most downstream
    /// rotor (s of simulated time), or `None` while the wakes are still on their way. A
    /// single turbine has no wake to wait for (0 s). Sensor and DEL windows that start after
    /// this time hold developed flow only.
    pub fn wakes_arrived_at_s(&self) -> Option<f64> {
        self.wakes_arrived_at_s
    }

    /// The developed-flow spin-up: step at the current yaw offsets until the wakes have
    /// passed the last rotor and one more sensor window (`sensor_window_s`) has gone by, so
    /// that every 10-minute window ending now holds developed flow only. `each_step` runs
    /// after every step with the farm and whether the wakes have arrived (a load recorder
    /// records from then on). Returns the steps taken.
    pub fn spin_up(&mut self, mut each_step: impl FnMut(&Farm, bool)) -> usize {
        let mut steps = 0;
        let window = self.cfg.sensor_window_s;
        loop {
            if let Some(t) = self.wakes_arrived_at_s {
                if self.t_s >= t + window - 1e-9 {
                    return steps;
                }
            }
            self.step();
            steps += 1;
            each_step(self, self.wakes_arrived_at_s.is_some());
        }
    }

    fn check_wake_arrival(&mut self) {
        if self.wakes_arrived_at_s.is_some() {
            return;
        }
        let x_last = self
            .turbines
            .iter()
            .map(|t| t.x_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let arrived = self
            .turbines
            .iter()
            .zip(&self.rings)
            .all(|(t, ring)| t.x_m >= x_last || ring.front().is_some_and(|p| p.x >= x_last));
        if arrived {
            self.wakes_arrived_at_s = Some(self.t_s);
        }
    }

    /// The config.
    pub fn config(&self) -> &FarmConfig {
        &self.cfg
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// Turbine states.
    pub fn turbines(&self) -> &[TurbineState] {
        &self.turbines
    }

    /// Sum of powers, kW.
    pub fn farm_power_kw(&self) -> f64 {
        self.turbines.iter().map(|t| t.power_kw).sum()
    }

    /// Advance one step of `dt_s`: actuators, particles, then the turbines' new inflow.
    pub fn step(&mut self) {
        let dt = self.cfg.dt_s;
        for t in &mut self.turbines {
            t.actuator.step(dt);
        }
        self.prefetch_rotors(dt);
        self.move_particles();
        self.t_s += dt;
        self.update_turbines();
        self.check_wake_arrival();
    }
}
