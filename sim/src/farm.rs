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

use crate::mann::{self, MannParams};
use crate::sensors::{sector_points, SectorInputs, SectorSensors, SlidingMean};
use crate::turbine::{TurbineCurves, YawActuator, HUB_HEIGHT_M, ROTOR_DIAMETER_M};
use crate::turbulence_box::{BoxGrid, TurbulenceBox};
use crate::wake::{
    AddedTurbulence, DeficitModel, DeflectionModel, ParticleMotionInput, RotorAverage,
    Superposition, WakeModels, WakeParts,
};
use std::collections::VecDeque;
use std::sync::Arc;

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
        }
    }

    /// `n` turbines in a row along the wind, `spacing_d` rotor diameters apart, the first at
    /// the origin (wind frame, m).
    pub fn inline_row(n: usize, spacing_d: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| (i as f64 * spacing_d * ROTOR_DIAMETER_M, 0.0))
            .collect()
    }

    fn farm_length_m(&self) -> f64 {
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

#[derive(Clone, Copy, Debug)]
struct Particle {
    x: f64,
    y: f64,
    z: f64,
    vy_f: f64,
    vz_f: f64,
    yaw_rad: f64,
    /// cos(yaw at release): projects the deficit onto the flow direction.
    cos_yaw: f64,
    ct: f64,
    u_emit: f64,
}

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
    vy_f: f64,
    vz_f: f64,
}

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
            let x =
                crate::loads::surrogate::features(&self.sector_inputs(i), self.window_yaw_deg(i));
            *o = surrogate.predict(&x);
        }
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

    /// Sector-sensor averages of turbine `i` over the sensor window.
    pub fn sector_inputs(&self, i: usize) -> SectorInputs {
        self.sensors[i].inputs()
    }

    #[inline]
    fn box_coords(&self, x: f64, y: f64, z: f64) -> (f64, f64, f64) {
        self.box_coords_at(x, y, z, 0.0)
    }

    #[inline]
    fn box_coords_at(&self, x: f64, y: f64, z: f64, tau_s: f64) -> (f64, f64, f64) {
        let g = self.turb.grid();
        let x = x - self.cfg.ws_ms * tau_s;
        // Box x moves with the flow; the row sits on the box's lateral centre line; box z is
        // height above ground (as DYNAMIKS samples a box: same region, same realisation).
        (x - self.cfg.ws_ms * self.t_s, y + 0.5 * g.ly(), z)
    }

    /// Ambient (no wakes) velocity at a point, m/s.
    pub fn ambient(&self, x: f64, y: f64, z: f64) -> [f64; 3] {
        let (bx, by, bz) = self.box_coords(x, y, z);
        let [u, v, w] = self.turb.sample_uvw(bx, by, bz);
        [self.cfg.ws_ms + u, v, w]
    }

    /// Wake deficit of turbine `j`'s wake at a point: (deficit m/s, deficit fraction,
    /// radial derivative per R, emitting wind speed).
    fn wake_at(&self, j: usize, x: f64, y: f64, z: f64) -> Option<(f64, f64, f64, f64)> {
        let t = &self.turbines[j];
        if x <= t.x_m {
            return None;
        }
        let ring = &self.rings[j];
        // Particles: front = oldest = farthest downstream; the rotor itself closes the ring.
        let rotor = Particle {
            x: t.x_m,
            y: t.y_m,
            z: HUB_HEIGHT_M,
            vy_f: 0.0,
            vz_f: 0.0,
            yaw_rad: t.actuator.yaw_deg.to_radians(),
            cos_yaw: t.actuator.yaw_deg.to_radians().cos(),
            ct: t.ct,
            u_emit: t.rotor_ws_ms,
        };
        let n = ring.len();
        let get = |k: usize| if k < n { ring[k] } else { rotor };
        if n == 0 || x > ring[0].x {
            return None;
        }
        // First index whose x is < x (x decreases along the ring).
        let k = ring.partition_point(|p| p.x >= x);
        let (a, b) = (get(k - 1), get(k));
        let span = a.x - b.x;
        let s = if span > 0.0 { (x - b.x) / span } else { 0.0 };
        let yc = b.y + s * (a.y - b.y);
        let zc = b.z + s * (a.z - b.z);
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let r_r = ((y - yc).powi(2) + (z - zc).powi(2)).sqrt() / radius;
        let eval = |p: &Particle| {
            let (d, dd) = self.models.deficit.deficit((x - t.x_m) / radius, p.ct, r_r);
            let proj = p.cos_yaw;
            (d * proj, dd * proj, p.u_emit)
        };
        let (da, dda, ua) = eval(&a);
        let (db, ddb, ub) = eval(&b);
        let frac = db + s * (da - db);
        let dfrac = ddb + s * (dda - ddb);
        let u_emit = ub + s * (ua - ub);
        Some((frac * u_emit, frac, dfrac, u_emit))
    }

    /// Streamwise wind at a point including all wakes except `own` (and added turbulence), m/s.
    fn waked_u(&self, own: usize, x: f64, y: f64, z: f64) -> (f64, f64) {
        self.waked_u_at(own, x, y, z, 0.0)
    }

    /// As `waked_u`, with the frozen turbulence advanced by `tau_s` (wakes as they are now):
    /// sub-step sampling for the rotating-blade load model.
    fn waked_u_at(&self, own: usize, x: f64, y: f64, z: f64, tau_s: f64) -> (f64, f64) {
        let (bx, by, bz) = self.box_coords_at(x, y, z, tau_s);
        let u_amb = self.cfg.ws_ms + self.turb.sample(0, bx, by, bz);
        let mut acc = 0.0;
        let mut added = 0.0;
        for j in 0..self.turbines.len() {
            if j == own {
                continue;
            }
            if let Some((d_ms, frac, dfrac, _u_emit)) = self.wake_at(j, x, y, z) {
                acc = self.models.superposition.add(acc, d_ms);
                if let Some(model) = self.models.added.as_ref() {
                    let sigma = model.sigma_ms(frac, dfrac);
                    let off = 37.0 * j as f64;
                    let xi =
                        self.models.small_scale.sample(0, bx + off, by + off, bz) / self.small_std;
                    added += sigma * xi;
                }
            }
        }
        (u_amb - self.models.superposition.finish(acc) + added, u_amb)
    }

    /// Inflow (u, v, w) at a point on turbine `i`'s rotor plane, offsets in m from the hub:
    /// ambient turbulence, wakes of the other turbines and wake-added turbulence.
    pub fn inflow_at(&self, i: usize, dy_m: f64, dz_m: f64) -> [f64; 3] {
        self.inflow_at_time(i, dy_m, dz_m, 0.0)
    }

    /// [`Farm::inflow_at`] `tau_s` seconds after the current time (turbulence advected,
    /// wakes frozen; `0 <= tau_s < dt_s` for sub-step sampling).
    pub fn inflow_at_time(&self, i: usize, dy_m: f64, dz_m: f64, tau_s: f64) -> [f64; 3] {
        let t = &self.turbines[i];
        let (x, y, z) = (t.x_m, t.y_m + dy_m, HUB_HEIGHT_M + dz_m);
        let (u, _) = self.waked_u_at(i, x, y, z, tau_s);
        let (bx, by, bz) = self.box_coords_at(x, y, z, tau_s);
        let [_, v, w] = self.turb.sample_uvw(bx, by, bz);
        [u, v, w]
    }

    fn update_turbines_without_sensors(&mut self) {
        for i in 0..self.turbines.len() {
            let t = &mut self.turbines[i];
            t.power_kw = self
                .models
                .curves
                .power_kw(t.rotor_ws_ms, t.actuator.yaw_deg);
            t.ct = self.models.curves.ct(t.rotor_ws_ms, t.actuator.yaw_deg);
        }
    }

    fn update_turbines(&mut self) {
        let radius = 0.5 * ROTOR_DIAMETER_M;
        for i in 0..self.turbines.len() {
            let (x, y) = (self.turbines[i].x_m, self.turbines[i].y_m);
            let mut ws = 0.0;
            let mut centre = self.cfg.ws_ms;
            for &(py, pz, w) in self.models.rotor.points() {
                let (u, _) = self.waked_u(i, x, y + py * radius, HUB_HEIGHT_M + pz * radius);
                ws += w * u;
                if py == 0.0 && pz == 0.0 {
                    centre = u;
                }
            }
            let mut sensor_u = [0.0f32; 60];
            for (k, &(py, pz)) in self.sensor_pts.iter().enumerate() {
                sensor_u[k] = self
                    .waked_u(i, x, y + py * radius, HUB_HEIGHT_M + pz * radius)
                    .0 as f32;
            }
            self.sensors[i].push(&sensor_u);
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
    }

    fn filter_alpha(&self) -> f64 {
        let fc = self.cfg.ws_ms / (self.cfg.cutoff_d * ROTOR_DIAMETER_M);
        1.0 - (-2.0 * std::f64::consts::PI * fc * self.cfg.dt_s).exp()
    }

    fn move_particles(&mut self) {
        let dt = self.cfg.dt_s;
        let alpha = self.filter_alpha();
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let x_last = self
            .turbines
            .iter()
            .map(|t| t.x_m)
            .fold(f64::NEG_INFINITY, f64::max);
        for j in 0..self.rings.len() {
            let x_emit = self.turbines[j].x_m;
            // A wake is tracked only as far as it can reach a rotor (plus 2 D), so the last
            // turbine's wake costs almost nothing.
            let max_dist = (x_last - x_emit) + 2.0 * ROTOR_DIAMETER_M;
            let mut ring = std::mem::take(&mut self.rings[j]);
            for p in ring.iter_mut() {
                let [_, v, w] = self.ambient(p.x, p.y, p.z);
                p.vy_f += alpha * (v - p.vy_f);
                p.vz_f += alpha * (w - p.vz_f);
                let dist = p.x - x_emit;
                let d_max = self.models.deficit.max_deficit(dist / radius, p.ct);
                let input = ParticleMotionInput {
                    max_deficit_ms: d_max * p.u_emit,
                    yaw_release_rad: p.yaw_rad,
                    ct: p.ct,
                    downstream_m: dist,
                    diameter_m: ROTOR_DIAMETER_M,
                    transport_ms: self.cfg.ws_ms,
                };
                let si = self.models.deflection.self_induced(&input);
                p.x += (self.cfg.ws_ms + si[0]) * dt;
                p.y += (p.vy_f + si[1]) * dt;
                p.z += (p.vz_f + si[2]) * dt;
            }
            while ring.front().is_some_and(|p| p.x - x_emit > max_dist) {
                ring.pop_front();
            }
            let t = &self.turbines[j];
            let release = ring
                .back()
                .is_none_or(|p| p.x - x_emit >= self.cfg.particle_spacing_d * ROTOR_DIAMETER_M);
            if release {
                ring.push_back(Particle {
                    x: x_emit,
                    y: t.y_m,
                    z: HUB_HEIGHT_M,
                    vy_f: t.vy_f,
                    vz_f: t.vz_f,
                    yaw_rad: t.actuator.yaw_deg.to_radians(),
                    cos_yaw: t.actuator.yaw_deg.to_radians().cos(),
                    ct: t.ct,
                    u_emit: t.rotor_ws_ms,
                });
            }
            self.rings[j] = ring;
        }
    }

    /// Advance one step of `dt_s`: actuators, particles, then the turbines' new inflow.
    pub fn step(&mut self) {
        let dt = self.cfg.dt_s;
        for t in &mut self.turbines {
            t.actuator.step(dt);
        }
        self.move_particles();
        self.t_s += dt;
        self.update_turbines();
        self.check_wake_arrival();
    }

    /// Number of live wake particles per turbine.
    pub fn particle_counts(&self) -> Vec<usize> {
        self.rings.iter().map(|r| r.len()).collect()
    }
}
