//! The DWM wake model split into its parts, each a trait with one default (as in PyWake and
//! DYNAMIKS): deficit, wake motion (meandering + deflection), superposition, added turbulence,
//! rotor average.

pub mod ainslie;

pub use ainslie::AinslieDeficit;

/// Quasi-steady wake deficit in the meandering frame of reference.
pub trait DeficitModel: Send + Sync {
    /// Deficit as a fraction of the emitting rotor's wind speed, and its radial derivative
    /// per R, at `x_r` rotor radii downstream and `r_r` radii from the wake centre, for thrust
    /// coefficient `ct`.
    fn deficit(&self, x_r: f64, ct: f64, r_r: f64) -> (f64, f64);

    /// Largest deficit of the profile (a fraction, `1 - min U`) at `x_r` radii downstream:
    /// the strength of the wake's self-induced motion. Default: scan r up to 1.5 R.
    fn max_deficit(&self, x_r: f64, ct: f64) -> f64 {
        (0..=30)
            .map(|i| self.deficit(x_r, ct, 0.05 * i as f64).0)
            .fold(0.0, f64::max)
    }
}

/// What a wake particle knows when its self-induced motion is computed.
#[derive(Clone, Copy, Debug)]
pub struct ParticleMotionInput {
    /// Largest deficit of the particle's profile (`u_emit (1 - min U)`), m/s.
    pub max_deficit_ms: f64,
    /// Yaw offset of the emitting rotor when the particle was released, rad.
    pub yaw_release_rad: f64,
    /// Thrust coefficient at release.
    pub ct: f64,
    /// Distance downstream of the emitting rotor, m.
    pub downstream_m: f64,
    /// Rotor diameter, m.
    pub diameter_m: f64,
    /// Transport (mean) wind speed, m/s.
    pub transport_ms: f64,
}

/// Self-induced particle velocity added to the filtered ambient velocity (deflection).
pub trait WakeMotion: Send + Sync {
    /// (dx/dt, dy/dt, dz/dt) added to the transport speed and the filtered turbulence, m/s.
    fn self_induced(&self, p: &ParticleMotionInput) -> [f64; 3];
}

/// Hill-vortex self-induced motion (DYNAMIKS' `HillVortexParticleMotion`, the paper's set-up):
/// `0.4 dU [-cos(theta), sin(theta), 0]`, theta = -yaw at release, dU the profile's largest
/// deficit in m/s (not projected by the yaw). Positive yaw moves the wake to -y; the wake also
/// advects a little slower than the free stream.
#[derive(Clone, Copy, Debug, Default)]
pub struct HillVortex;

impl WakeMotion for HillVortex {
    fn self_induced(&self, p: &ParticleMotionInput) -> [f64; 3] {
        let theta = -p.yaw_release_rad;
        let k = 0.4 * p.max_deficit_ms;
        [-k * theta.cos(), k * theta.sin(), 0.0]
    }
}

/// Jimenez et al. (2010) deflection as a particle velocity: the wake centre line leaves the
/// rotor at skew angle `xi0 = 0.3 yaw / cos(yaw) (1 - sqrt(1 - Ct cos yaw))` (Ct as released,
/// already including cos^2 yaw) and the angle decays as `xi0 / (1 + beta x / D)^2`, beta = 0.1.
#[derive(Clone, Copy, Debug)]
pub struct Jimenez {
    /// Wake expansion coefficient.
    pub beta: f64,
}

impl Default for Jimenez {
    fn default() -> Self {
        Jimenez { beta: 0.1 }
    }
}

impl WakeMotion for Jimenez {
    fn self_induced(&self, p: &ParticleMotionInput) -> [f64; 3] {
        let y = p.yaw_release_rad;
        let cy = y.cos();
        let xi0 = 0.3 * y / cy * (1.0 - (1.0 - (p.ct / (cy * cy)).min(1.0) * cy).max(0.0).sqrt());
        let xi = xi0 / (1.0 + self.beta * p.downstream_m / p.diameter_m).powi(2);
        [0.0, -p.transport_ms * xi.tan(), 0.0]
    }
}

/// How deficits of several wakes combine at a point.
pub trait Superposition: Send + Sync {
    /// Fold one more deficit (m/s) into the accumulator.
    fn add(&self, acc: f64, deficit_ms: f64) -> f64;
    /// The combined deficit from the accumulator.
    fn finish(&self, acc: f64) -> f64;
}

/// Linear sum of deficits (DYNAMIKS' default).
#[derive(Clone, Copy, Debug, Default)]
pub struct LinearSum;

impl Superposition for LinearSum {
    fn add(&self, acc: f64, d: f64) -> f64 {
        acc + d
    }
    fn finish(&self, acc: f64) -> f64 {
        acc
    }
}

/// Root of the sum of squared deficits.
#[derive(Clone, Copy, Debug, Default)]
pub struct SquaredSum;

impl Superposition for SquaredSum {
    fn add(&self, acc: f64, d: f64) -> f64 {
        acc + d * d
    }
    fn finish(&self, acc: f64) -> f64 {
        acc.sqrt()
    }
}

/// Wake-added turbulence: the standard deviation, in m/s, of the small-scale fluctuation
/// added inside a wake.
pub trait AddedTurbulence: Send + Sync {
    /// From the local deficit fraction and its radial derivative per R.
    fn sigma_ms(&self, deficit: f64, d_deficit_dr: f64) -> f64;
}

/// Madsen-style weight `0.6 |deficit| + 0.35 |d deficit / dr| R` applied to an isotropic
/// small-scale field with a standard deviation of 1 m/s (DYNAMIKS' km1, km2 and scaling).
#[derive(Clone, Copy, Debug)]
pub struct MadsenAddedTurbulence {
    /// Weight of the deficit.
    pub km1: f64,
    /// Weight of the deficit gradient.
    pub km2: f64,
}

impl Default for MadsenAddedTurbulence {
    fn default() -> Self {
        MadsenAddedTurbulence {
            km1: 0.6,
            km2: 0.35,
        }
    }
}

impl AddedTurbulence for MadsenAddedTurbulence {
    fn sigma_ms(&self, deficit: f64, d_deficit_dr: f64) -> f64 {
        self.km1 * deficit.abs() + self.km2 * d_deficit_dr.abs()
    }
}

/// Points and weights of a rotor average, (y/R, z/R, weight), weights summing to 1.
pub trait RotorAverage: Send + Sync {
    /// The quadrature points.
    fn points(&self) -> &[(f64, f64, f64)];
}

/// DYNAMIKS' 7-point rule: centre 0.25, six points on a ring at 0.8165 R, 0.125 each.
#[derive(Clone, Debug)]
pub struct SevenPoint {
    pts: [(f64, f64, f64); 7],
}

impl Default for SevenPoint {
    fn default() -> Self {
        let (a, b, c) = (0.8165, 0.4082, 0.7071);
        SevenPoint {
            pts: [
                (0.0, 0.0, 0.25),
                (a, 0.0, 0.125),
                (-a, 0.0, 0.125),
                (b, c, 0.125),
                (b, -c, 0.125),
                (-b, c, 0.125),
                (-b, -c, 0.125),
            ],
        }
    }
}

impl RotorAverage for SevenPoint {
    fn points(&self) -> &[(f64, f64, f64)] {
        &self.pts
    }
}
