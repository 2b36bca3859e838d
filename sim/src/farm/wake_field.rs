//! Particles and wake evaluation: the wake particles each rotor releases and how they move
//! (filtered ambient turbulence plus the deflection model's self-induced motion), and the
//! flow at a point (ambient turbulence, the superposed deficits of the other rotors' wakes,
//! wake-added turbulence).

use super::Farm;
use crate::turbine::{HUB_HEIGHT_M, ROTOR_DIAMETER_M};
use crate::wake::ParticleMotionInput;

/// How many particles ahead `move_particles` asks for the turbulence a particle samples.
const PREFETCH_AHEAD: usize = 6;

/// A wake where it crosses one rotor's plane (see `Farm::wake_crossing`).
#[derive(Clone, Copy, Debug)]
pub struct WakeCrossing {
    source: usize,
    /// Distance downstream of the source rotor, R.
    x_r: f64,
    /// Interpolation weight of the downstream particle `a` (0 at `b`).
    s: f64,
    yc: f64,
    zc: f64,
    /// (ct, cos yaw at release, emitting wind speed) of the bracketing particles.
    a: (f64, f64, f64),
    b: (f64, f64, f64),
}

/// The wakes that reach one rotor in one flow step ([`Farm::rotor_wakes`]).
pub type RotorWakes = Vec<WakeCrossing>;

#[derive(Clone, Copy, Debug)]
pub(crate) struct Particle {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
    pub(crate) vy_f: f64,
    pub(crate) vz_f: f64,
    pub(crate) yaw_rad: f64,
    /// cos(yaw at release): projects the deficit onto the flow direction.
    pub(crate) cos_yaw: f64,
    pub(crate) ct: f64,
    pub(crate) u_emit: f64,
}

impl Farm {
    #[inline]
    pub(crate) fn box_coords(&self, x: f64, y: f64, z: f64) -> (f64, f64, f64) {
        self.box_coords_at(x, y, z, 0.0)
    }

    #[inline]
    pub(crate) fn box_coords_at(&self, x: f64, y: f64, z: f64, tau_s: f64) -> (f64, f64, f64) {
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

    /// Where turbine `j`'s wake crosses the plane `x` (m): the two particles that bracket
    /// `x` and the interpolated centre; `None` upstream of the rotor or beyond the wake's
    /// end. Every point of a rotor lies in one such plane, so this is done once per
    /// (source, rotor) pair and step, not once per point.
    pub(crate) fn wake_crossing(&self, j: usize, x: f64) -> Option<WakeCrossing> {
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
        let radius = 0.5 * ROTOR_DIAMETER_M;
        Some(WakeCrossing {
            source: j,
            x_r: (x - t.x_m) / radius,
            s,
            yc: b.y + s * (a.y - b.y),
            zc: b.z + s * (a.z - b.z),
            a: (a.ct, a.cos_yaw, a.u_emit),
            b: (b.ct, b.cos_yaw, b.u_emit),
        })
    }

    /// Whether a crossing can touch any point within `reach_r` radii of the hub at (y, z):
    /// a wake whose centre is beyond the deficit's radial extent from all of them adds
    /// exactly zero deficit and zero added turbulence, so skipping it changes no bit.
    fn reaches(&self, c: &WakeCrossing, y: f64, z: f64, reach_r: f64) -> bool {
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let d_r = ((y - c.yc).powi(2) + (z - c.zc).powi(2)).sqrt() / radius;
        // The margin absorbs rounding in the triangle inequality.
        d_r - reach_r < self.models.deficit.radial_extent_r() - 1e-6
    }

    /// The wakes that reach turbine `i`'s rotor points (all within `reach_r` radii of the
    /// hub), in source order, into `out` (cleared first; no allocation once it has grown).
    pub(crate) fn wakes_reaching(&self, i: usize, reach_r: f64, out: &mut Vec<WakeCrossing>) {
        out.clear();
        let t = &self.turbines[i];
        for j in 0..self.turbines.len() {
            if j == i {
                continue;
            }
            if let Some(c) = self.wake_crossing(j, t.x_m) {
                if self.reaches(&c, t.y_m, HUB_HEIGHT_M, reach_r) {
                    out.push(c);
                }
            }
        }
    }

    /// A crossing's deficit at (y, z) in its plane: (deficit m/s, deficit fraction,
    /// radial derivative per R, emitting wind speed).
    #[inline]
    fn deficit_in(&self, c: &WakeCrossing, y: f64, z: f64) -> (f64, f64, f64, f64) {
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let r_r = ((y - c.yc).powi(2) + (z - c.zc).powi(2)).sqrt() / radius;
        let eval = |(ct, cos_yaw, u_emit): (f64, f64, f64)| {
            let (d, dd) = self.models.deficit.deficit(c.x_r, ct, r_r);
            (d * cos_yaw, dd * cos_yaw, u_emit)
        };
        let (da, dda, ua) = eval(c.a);
        let (db, ddb, ub) = eval(c.b);
        let s = c.s;
        let frac = db + s * (da - db);
        let dfrac = ddb + s * (dda - ddb);
        let u_emit = ub + s * (ua - ub);
        (frac * u_emit, frac, dfrac, u_emit)
    }

    /// Streamwise wind at a point of a rotor plane under the wakes `wakes` (from
    /// [`Farm::wakes_reaching`]) with wake-added turbulence, and the ambient wind, m/s; the
    /// frozen turbulence advanced by `tau_s` (sub-step sampling for the blade load model).
    pub(crate) fn waked_u_with(
        &self,
        wakes: &[WakeCrossing],
        y: f64,
        z: f64,
        bx: f64,
        by: f64,
        bz: f64,
    ) -> (f64, f64) {
        let u_amb = self.cfg.ws_ms + self.turb.sample(0, bx, by, bz);
        let mut acc = 0.0;
        let mut added = 0.0;
        for c in wakes {
            let (d_ms, frac, dfrac, _u_emit) = self.deficit_in(c, y, z);
            acc = self.models.superposition.add(acc, d_ms);
            if let Some(model) = self.models.added.as_ref() {
                let sigma = model.sigma_ms(frac, dfrac);
                let off = 37.0 * c.source as f64;
                let xi = self.models.small_scale.sample(0, bx + off, by + off, bz) / self.small_std;
                added += sigma * xi;
            }
        }
        (u_amb - self.models.superposition.finish(acc) + added, u_amb)
    }

    /// Streamwise wind at hub height at a point of the wind frame (m): ambient turbulence
    /// minus the superposed deficits of every wake there (no added turbulence): the field a
    /// flow figure shows.
    pub fn hub_height_u(&self, x: f64, y: f64) -> f64 {
        let z = HUB_HEIGHT_M;
        let (bx, by, bz) = self.box_coords(x, y, z);
        let u_amb = self.cfg.ws_ms + self.turb.sample(0, bx, by, bz);
        let mut acc = 0.0;
        for j in 0..self.turbines.len() {
            if let Some(c) = self.wake_crossing(j, x) {
                acc = self
                    .models
                    .superposition
                    .add(acc, self.deficit_in(&c, y, z).0);
            }
        }
        u_amb - self.models.superposition.finish(acc)
    }

    /// Inflow (u, v, w) at a point on turbine `i`'s rotor plane, offsets in m from the hub:
    /// ambient turbulence, wakes of the other turbines and wake-added turbulence.
    pub fn inflow_at(&self, i: usize, dy_m: f64, dz_m: f64) -> [f64; 3] {
        self.inflow_at_time(i, dy_m, dz_m, 0.0)
    }

    /// [`Farm::inflow_at`] `tau_s` seconds after the current time (turbulence advected,
    /// wakes frozen; `0 <= tau_s < dt_s` for sub-step sampling).
    pub fn inflow_at_time(&self, i: usize, dy_m: f64, dz_m: f64, tau_s: f64) -> [f64; 3] {
        let mut wakes = Vec::new();
        let reach_r = (dy_m.hypot(dz_m) / (0.5 * ROTOR_DIAMETER_M)).max(1.0);
        self.wakes_reaching(i, reach_r, &mut wakes);
        self.inflow_with(&wakes, i, dy_m, dz_m, tau_s)
    }

    /// [`Farm::inflow_at_time`] with the wakes reaching the rotor found once
    /// ([`Farm::rotor_wakes`]) and shared by many points: the blade load model's path.
    pub fn inflow_with(
        &self,
        wakes: &RotorWakes,
        i: usize,
        dy_m: f64,
        dz_m: f64,
        tau_s: f64,
    ) -> [f64; 3] {
        let t = &self.turbines[i];
        let (x, y, z) = (t.x_m, t.y_m + dy_m, HUB_HEIGHT_M + dz_m);
        let (bx, by, bz) = self.box_coords_at(x, y, z, tau_s);
        let (u, _) = self.waked_u_with(wakes, y, z, bx, by, bz);
        let [_, v, w] = self.turb.sample_uvw(bx, by, bz);
        [u, v, w]
    }

    /// Ask for the turbulence [`Farm::inflow_with`] at the same arguments will read, without
    /// waiting for it (no value changes): the blade load model asks one sub-step ahead.
    pub fn prefetch_inflow(&self, wakes: &RotorWakes, i: usize, dy_m: f64, dz_m: f64, tau_s: f64) {
        let t = &self.turbines[i];
        let (bx, by, bz) = self.box_coords_at(t.x_m, t.y_m + dy_m, HUB_HEIGHT_M + dz_m, tau_s);
        self.turb.prefetch(bx, by, bz);
        if self.models.added.is_some() {
            for c in wakes {
                let off = 37.0 * c.source as f64;
                self.models.small_scale.prefetch(bx + off, by + off, bz);
            }
        }
    }

    /// The wakes that reach turbine `i`'s rotor disk (points within one radius of the hub)
    /// now, into `out`; pass it to [`Farm::inflow_with`] for every point of that rotor in
    /// this flow step.
    pub fn rotor_wakes(&self, i: usize, out: &mut RotorWakes) {
        self.wakes_reaching(i, 1.0, out);
    }

    pub(crate) fn filter_alpha(&self) -> f64 {
        let fc = self.cfg.ws_ms / (self.cfg.cutoff_d * ROTOR_DIAMETER_M);
        1.0 - (-2.0 * std::f64::consts::PI * fc * self.cfg.dt_s).exp()
    }

    pub(crate) fn move_particles(&mut self) {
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
            // Each particle samples the box somewhere else (a miss to DRAM): ask for the one
            // `PREFETCH_AHEAD` particles on while this one moves (no value changes).
            let ahead = |ring: &std::collections::VecDeque<Particle>, k: usize| {
                if let Some(q) = ring.get(k) {
                    let (bx, by, bz) = self.box_coords(q.x, q.y, q.z);
                    self.turb.prefetch(bx, by, bz);
                }
            };
            for k in 0..PREFETCH_AHEAD {
                ahead(&ring, k);
            }
            for k in 0..ring.len() {
                ahead(&ring, k + PREFETCH_AHEAD);
                let p = &mut ring[k];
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

    /// Number of live wake particles per turbine.
    pub fn particle_counts(&self) -> Vec<usize> {
        self.rings.iter().map(|r| r.len()).collect()
    }
}
