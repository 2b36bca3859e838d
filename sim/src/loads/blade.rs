//! Reduced-order blade-root flapwise bending moment of the SWT-2.3-93.
//!
//! Three rigid blades (R = 46.5 m, hub radius 1.5 m) at the rotor speed the turbine runs at
//! for its rotor-effective wind; 12 blade elements each sample the simulated inflow (ambient
//! turbulence plus wakes plus added turbulence) at their rotating positions; quasi-steady
//! blade-element forces from the relative velocity, including the in-plane wind component of
//! a yawed rotor (the advancing/retreating-blade effect); root moment = sum of element
//! out-of-plane forces times their distance from the root.
//!
//! The SWT-2.3-93 blade geometry is not public: the blade is an idealised Betz-optimal design
//! for the tip-speed ratio 8 (twist and chord from the optimum inflow angle, chord capped at
//! 3.5 m), with a thin-airfoil lift slope up to stall. Rotor speed: 6-16 rpm (the turbine's
//! published range), tracking tip-speed ratio 8 below rated; pitch 0 deg up to 11.5 m/s, then
//! 2.2 deg per m/s (a linear stand-in for the pitch schedule). Absolute moments are therefore
//! indicative; the DEL surrogate and the reward use relative changes.

use crate::farm::Farm;
use crate::turbine::ROTOR_DIAMETER_M;
use crate::wake::ainslie::axial_induction;

/// Blades.
pub const BLADES: usize = 3;
/// Elements per blade.
pub const ELEMENTS: usize = 12;
/// Hub radius, m.
pub const HUB_RADIUS_M: f64 = 1.5;
/// Design tip-speed ratio.
pub const TSR: f64 = 8.0;
/// Rotor speed range, rpm (SWT-2.3-93 data sheet).
pub const RPM_MIN: f64 = 6.0;
/// See [`RPM_MIN`].
pub const RPM_MAX: f64 = 16.0;
const RHO: f64 = 1.225;
const ALPHA_DESIGN_RAD: f64 = 0.105; // 6 deg
const CL_MAX: f64 = 1.3;
const CD: f64 = 0.012;

/// Blade geometry and operating schedule.
#[derive(Clone, Debug)]
pub struct BladeModel {
    r: [f64; ELEMENTS],
    dr: f64,
    chord: [f64; ELEMENTS],
    twist: [f64; ELEMENTS],
}

impl Default for BladeModel {
    fn default() -> Self {
        let radius = 0.5 * ROTOR_DIAMETER_M;
        let dr = (radius - HUB_RADIUS_M) / ELEMENTS as f64;
        let r: [f64; ELEMENTS] = std::array::from_fn(|k| HUB_RADIUS_M + (k as f64 + 0.5) * dr);
        let cl_design = 2.0 * std::f64::consts::PI * ALPHA_DESIGN_RAD;
        let phi: [f64; ELEMENTS] =
            std::array::from_fn(|k| (2.0 / 3.0) * (radius / (TSR * r[k])).atan());
        let chord = std::array::from_fn(|k| {
            (8.0 * std::f64::consts::PI * r[k] * (1.0 - phi[k].cos()) / (BLADES as f64 * cl_design))
                .min(3.5)
        });
        let twist = std::array::from_fn(|k| phi[k] - ALPHA_DESIGN_RAD);
        BladeModel {
            r,
            dr,
            chord,
            twist,
        }
    }
}

/// Rotor speed for a rotor-effective wind speed, rad/s.
pub fn rotor_speed_rad_s(u_ms: f64) -> f64 {
    let to_rad = std::f64::consts::TAU / 60.0;
    (TSR * u_ms / (0.5 * ROTOR_DIAMETER_M)).clamp(RPM_MIN * to_rad, RPM_MAX * to_rad)
}

/// Collective pitch for a rotor-effective wind speed, rad.
pub fn pitch_rad(u_ms: f64) -> f64 {
    (2.2 * (u_ms - 11.5)).max(0.0).to_radians()
}

impl BladeModel {
    /// Radii of the elements, m.
    pub fn radii(&self) -> &[f64; ELEMENTS] {
        &self.r
    }

    /// Root flapwise moment (kNm) of a blade at azimuth `psi` (0 = up, rotating clockwise seen
    /// from upwind) given the inflow (u, v, w) at each element, rotor speed `omega`, yaw
    /// offset `yaw_rad`, axial induction `a` and pitch.
    pub fn root_moment_knm(
        &self,
        inflow: &[[f64; 3]; ELEMENTS],
        psi: f64,
        omega: f64,
        yaw_rad: f64,
        a: f64,
        pitch: f64,
    ) -> f64 {
        let (sg, cg) = yaw_rad.sin_cos();
        let (sp, cp) = psi.sin_cos();
        let mut m = 0.0;
        for (k, &[u, v, w]) in inflow.iter().enumerate() {
            // Rotor normal n = (cos g, sin g, 0), in-plane horizontal h = (-sin g, cos g, 0).
            let un = u * cg + v * sg;
            let uh = -u * sg + v * cg;
            // Blade velocity direction in (h, z): (-cos psi, -sin psi); the air's velocity
            // relative to the blade, tangential part: omega r + uh cos psi + w sin psi.
            let wt = omega * self.r[k] + uh * cp + w * sp;
            let wn = un * (1.0 - a);
            let phi = wn.atan2(wt);
            let alpha = phi - self.twist[k] - pitch;
            let cl = (2.0 * std::f64::consts::PI * alpha).clamp(-CL_MAX, CL_MAX);
            let q = 0.5 * RHO * (wn * wn + wt * wt) * self.chord[k];
            let f_flap = q * (cl * phi.cos() + CD * phi.sin()) * self.dr;
            m += f_flap * (self.r[k] - HUB_RADIUS_M);
        }
        m / 1000.0
    }
}

/// Root flapwise moment series of one turbine: steps the blades through each flow step in
/// `sub_steps` sub-steps (10 per 1 s step = 10 Hz, which resolves 1P = 0.27 Hz and
/// 3P = 0.8 Hz at 16 rpm).
#[derive(Clone, Debug)]
pub struct FlapLoads {
    model: BladeModel,
    turbine: usize,
    sub_steps: usize,
    azimuth: f64,
    /// Blade 0's root flapwise moment, kNm, one value per sub-step.
    pub series_knm: Vec<f64>,
    /// The wakes reaching this rotor in the step being sampled (reused).
    wakes: crate::farm::RotorWakes,
}

impl FlapLoads {
    /// Loads of `turbine`, sampled `sub_steps` times per flow step.
    pub fn new(turbine: usize, sub_steps: usize) -> Self {
        FlapLoads {
            model: BladeModel::default(),
            turbine,
            sub_steps: sub_steps.max(1),
            azimuth: 0.0,
            series_knm: Vec::new(),
            wakes: Vec::new(),
        }
    }

    /// Sample rate, Hz, for a flow step `dt_s`.
    pub fn rate_hz(&self, dt_s: f64) -> f64 {
        self.sub_steps as f64 / dt_s
    }

    /// Record the sub-steps of the farm's current flow step into `series_knm`.
    pub fn record(&mut self, farm: &Farm) {
        let mut series = std::mem::take(&mut self.series_knm);
        self.sample(farm, |m| series.push(m));
        self.series_knm = series;
    }

    /// The sub-steps of the farm's current flow step, each moment (kNm) handed to `sink`
    /// in time order; stores nothing (the allocation-free path of [`super::FarmLoads`]).
    pub fn sample(&mut self, farm: &Farm, mut sink: impl FnMut(f64)) {
        let t = &farm.turbines()[self.turbine];
        let dt = farm.config().dt_s;
        let omega = rotor_speed_rad_s(t.rotor_ws_ms);
        let a = axial_induction(t.ct.clamp(0.0, 1.0));
        let pitch = pitch_rad(t.rotor_ws_ms);
        let yaw = t.actuator.yaw_deg.to_radians();
        let mut inflow = [[0.0; 3]; ELEMENTS];
        // The wakes are frozen within the flow step: find the ones reaching this rotor once.
        let mut wakes = std::mem::take(&mut self.wakes);
        farm.rotor_wakes(self.turbine, &mut wakes);
        for s in 0..self.sub_steps {
            let tau = s as f64 * dt / self.sub_steps as f64;
            let psi = self.azimuth;
            let (sp, cp) = psi.sin_cos();
            for (k, &r) in self.model.radii().iter().enumerate() {
                // Position on the (unrotated) rotor plane: y = -r sin psi (clockwise from upwind).
                inflow[k] = farm.inflow_with(&wakes, self.turbine, -r * sp, r * cp, tau);
            }
            self.azimuth =
                (self.azimuth + omega * dt / self.sub_steps as f64) % std::f64::consts::TAU;
            if s + 1 < self.sub_steps {
                // The next sub-step's points sit elsewhere in the box: ask for them now.
                let tau = (s + 1) as f64 * dt / self.sub_steps as f64;
                let (sp, cp) = self.azimuth.sin_cos();
                for &r in self.model.radii() {
                    farm.prefetch_inflow(&wakes, self.turbine, -r * sp, r * cp, tau);
                }
            }
            sink(
                self.model
                    .root_moment_knm(&inflow, psi, omega, yaw, a, pitch),
            );
        }
        self.wakes = wakes;
    }
}
