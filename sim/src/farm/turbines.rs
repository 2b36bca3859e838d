//! Turbines and sensors: each turbine's state and outputs (rotor-averaged wind, power,
//! thrust, nacelle sensors), its rotor-sector sensors and yaw window, yaw commands, and the
//! DEL estimates from those windows.

use super::Farm;
use crate::sensors::SectorInputs;
use crate::turbine::{YawActuator, HUB_HEIGHT_M, ROTOR_DIAMETER_M};

/// State and outputs of one turbine.
#[derive(Clone, Debug)]
pub struct TurbineState {
    /// Position in the wind frame, m.
    pub x_m: f64,
    /// Position in the wind frame, m.
    pub y_m: f64,
    /// Yaw drive.
    pub actuator: YawActuator,
    /// Rotor-effective wind speed, m/s.
    pub rotor_ws_ms: f64,
    /// Electrical power, kW.
    pub power_kw: f64,
    /// Thrust coefficient (in yaw).
    pub ct: f64,
    /// Nacelle anemometer wind speed (rotor centre), m/s.
    pub nacelle_ws_ms: f64,
    /// Nacelle vane wind direction, deg.
    pub nacelle_wd_deg: f64,
    /// Filtered ambient lateral and vertical velocity at the rotor centre (new particles).
    pub(crate) vy_f: f64,
    pub(crate) vz_f: f64,
}

impl Farm {
    /// Yaw-offset setpoints, deg (the actuators follow at the rate limit).
    pub fn set_yaw_setpoints(&mut self, setpoints_deg: &[f64]) {
        for (t, &s) in self.turbines.iter_mut().zip(setpoints_deg) {
            t.actuator.command(s);
        }
    }

    /// Put each turbine's yaw offset (and setpoint) to the given value at once, clamped to the
    /// range (a farm that starts yawed).
    pub fn reset_yaw_to(&mut self, deg: &[f64]) {
        for (t, &d) in self.turbines.iter_mut().zip(deg) {
            t.actuator.command(d);
            t.actuator.yaw_deg = t.actuator.setpoint_deg;
        }
        self.update_turbines_without_sensors();
    }

    /// DEL estimate per turbine (kNm) from the surrogate on the 10-minute sector averages and
    /// the current yaw offset: the in-the-loop load signal of the reward.
    pub fn del_estimates(&self, surrogate: &crate::loads::surrogate::DelSurrogate) -> Vec<f64> {
        let mut out = vec![0.0; self.turbines.len()];
        self.del_estimates_into(surrogate, &mut out);
        out
    }

    /// [`Farm::del_estimates`] into `out` (one per turbine), without allocating. The yaw input
    /// is the yaw offset's mean over the same window as the sector statistics, as in the
    /// surrogate's training data.
    pub fn del_estimates_into(
        &self,
        surrogate: &crate::loads::surrogate::DelSurrogate,
        out: &mut [f64],
    ) {
        for (i, o) in out.iter_mut().enumerate().take(self.turbines.len()) {
            *o = surrogate.predict(&self.surrogate_features(i));
        }
    }

    /// Turbine `i`'s DEL-surrogate inputs now: its sector statistics, window-mean yaw and
    /// the farm's ambient wind speed and TI (`FEATURE_NAMES` order).
    pub fn surrogate_features(&self, i: usize) -> [f32; crate::loads::surrogate::SURROGATE_INPUTS] {
        crate::loads::surrogate::features(
            &self.sector_inputs(i),
            self.window_yaw_deg(i),
            (self.cfg.ws_ms, self.cfg.ti),
        )
    }

    /// Mean yaw offset of turbine `i` over the sensor window, deg.
    pub fn window_yaw_deg(&self, i: usize) -> f64 {
        self.yaw_windows[i].mean()
    }

    /// Samples in the sensor windows (all turbines have the same).
    pub fn sensor_window_len(&self) -> usize {
        self.sensors.first().map_or(0, |s| s.len())
    }

    /// Empty the sector-sensor windows (start of a 10-minute analysis).
    pub fn clear_sensors(&mut self) {
        for s in &mut self.sensors {
            s.clear();
        }
        for w in &mut self.yaw_windows {
            w.clear();
        }
    }

    /// Sector-sensor averages of turbine `i` over the sensor window (NaN when the farm's
    /// config has `sector_sensors` off).
    pub fn sector_inputs(&self, i: usize) -> SectorInputs {
        if !self.cfg.sector_sensors {
            return SectorInputs {
                ws_ms: [f64::NAN; 4],
                ti: [f64::NAN; 4],
                asym_std_ms: [f64::NAN; 2],
            };
        }
        self.sensors[i].inputs()
    }

    /// Ask for the turbulence every rotor samples `ahead_s` from now before the first is
    /// needed, so the misses overlap each other and the work before (the particles) instead
    /// of stalling one sample after another (no value changes).
    pub(crate) fn prefetch_rotors(&self, ahead_s: f64) {
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let added = self.models.added.is_some();
        for (i, t) in self.turbines.iter().enumerate() {
            let (bx, by, bz) = self.box_coords_at(t.x_m, t.y_m, HUB_HEIGHT_M, ahead_s);
            let (ys, zs) = ((by - radius, by + radius), (bz - radius, bz + radius));
            self.turb.prefetch_window(bx, ys, zs);
            // The small-scale field of each upstream wake (`waked_u_with`'s offsets).
            for (j, s) in self.turbines.iter().enumerate() {
                if added && j != i && s.x_m < t.x_m {
                    let off = 37.0 * j as f64;
                    self.models
                        .small_scale
                        .prefetch_window(bx + off, (ys.0 + off, ys.1 + off), zs);
                }
            }
        }
    }

    pub(crate) fn update_turbines_without_sensors(&mut self) {
        for i in 0..self.turbines.len() {
            let t = &mut self.turbines[i];
            t.power_kw = self
                .models
                .curves
                .power_kw(t.rotor_ws_ms, t.actuator.yaw_deg);
            t.ct = self.models.curves.ct(t.rotor_ws_ms, t.actuator.yaw_deg);
        }
    }

    pub(crate) fn update_turbines(&mut self) {
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let mut wakes = std::mem::take(&mut self.wake_buf);
        for i in 0..self.turbines.len() {
            let (x, y) = (self.turbines[i].x_m, self.turbines[i].y_m);
            // Rotor and sensor points all lie within one radius of the hub.
            self.wakes_reaching(i, 1.0, &mut wakes);
            let waked_u = |py: f64, pz: f64| {
                let (yy, zz) = (y + py * radius, HUB_HEIGHT_M + pz * radius);
                let (bx, by, bz) = self.box_coords(x, yy, zz);
                self.waked_u_with(&wakes, yy, zz, bx, by, bz).0
            };
            let mut ws = 0.0;
            let mut centre = self.cfg.ws_ms;
            for &(py, pz, w) in self.models.rotor.points() {
                let u = waked_u(py, pz);
                ws += w * u;
                if py == 0.0 && pz == 0.0 {
                    centre = u;
                }
            }
            if self.cfg.sector_sensors {
                let mut sensor_u = [0.0f32; 60];
                for (k, &(py, pz)) in self.sensor_pts.iter().enumerate() {
                    sensor_u[k] = waked_u(py, pz) as f32;
                }
                self.sensors[i].push(&sensor_u);
            }
            let yaw_now = self.turbines[i].actuator.yaw_deg;
            self.yaw_windows[i].push(yaw_now);
            let [_, v, w] = self.ambient(x, y, HUB_HEIGHT_M);
            let alpha = self.filter_alpha();
            let t = &mut self.turbines[i];
            t.vy_f += alpha * (v - t.vy_f);
            t.vz_f += alpha * (w - t.vz_f);
            t.rotor_ws_ms = ws.max(0.0);
            t.power_kw = self
                .models
                .curves
                .power_kw(t.rotor_ws_ms, t.actuator.yaw_deg);
            t.ct = self.models.curves.ct(t.rotor_ws_ms, t.actuator.yaw_deg);
            t.nacelle_ws_ms = centre;
            // Meteorological direction: flow toward +y (left) means wind from the right.
            t.nacelle_wd_deg = (self.cfg.wd_deg - v.atan2(centre).to_degrees()).rem_euclid(360.0);
        }
        self.wake_buf = wakes;
    }
}
