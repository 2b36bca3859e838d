//! Deflection models: the self-induced velocity of a wake particle, added to its transport
//! speed and filtered ambient turbulence, that moves a yawed rotor's wake sideways.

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
pub trait DeflectionModel: Send + Sync {
    /// (dx/dt, dy/dt, dz/dt) added to the transport speed and the filtered turbulence, m/s.
    fn self_induced(&self, p: &ParticleMotionInput) -> [f64; 3];
}

/// Hill-vortex self-induced motion (DYNAMIKS' `HillVortexParticleMotion`, the paper's set-up):
/// `0.4 dU [-cos(theta), sin(theta), 0]`, theta = -yaw at release, dU the profile's largest
/// deficit in m/s (not projected by the yaw). Positive yaw moves the wake to -y; the wake also
/// advects a little slower than the free stream.
#[derive(Clone, Copy, Debug, Default)]
pub struct HillVortex;

impl DeflectionModel for HillVortex {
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

impl DeflectionModel for Jimenez {
    fn self_induced(&self, p: &ParticleMotionInput) -> [f64; 3] {
        let y = p.yaw_release_rad;
        let cy = y.cos();
        let xi0 = 0.3 * y / cy * (1.0 - (1.0 - (p.ct / (cy * cy)).min(1.0) * cy).max(0.0).sqrt());
        let xi = xi0 / (1.0 + self.beta * p.downstream_m / p.diameter_m).powi(2);
        [0.0, -p.transport_ms * xi.tan(), 0.0]
    }
}

/// No self-induced motion: wakes only meander with the filtered turbulence (a reference to
/// see how much of a steering gain the deflection model gives).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoDeflection;

impl DeflectionModel for NoDeflection {
    fn self_induced(&self, _p: &ParticleMotionInput) -> [f64; 3] {
        [0.0; 3]
    }
}
