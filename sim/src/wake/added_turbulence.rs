//! Wake-added turbulence models: the standard deviation of the small-scale fluctuation added
//! inside a wake.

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
