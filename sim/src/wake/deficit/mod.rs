//! Wake deficit models: the quasi-steady deficit in the meandering frame of reference.

pub mod ainslie;

pub use ainslie::AinslieDeficit;

/// Quasi-steady wake deficit in the meandering frame of reference.
pub trait DeficitModel: Send + Sync {
    /// Deficit as a fraction of the emitting rotor's wind speed, and its radial derivative
    /// per R, at `x_r` rotor radii downstream and `r_r` radii from the wake centre, for thrust
    /// coefficient `ct`.
    fn deficit(&self, x_r: f64, ct: f64, r_r: f64) -> (f64, f64);

    /// Radius (in R, from the wake centre) beyond which the deficit and its derivative are
    /// exactly zero, so the farm may skip a wake whose centre is farther than this from
    /// every point of a rotor without changing a bit. Default: unbounded (never skipped).
    fn radial_extent_r(&self) -> f64 {
        f64::INFINITY
    }

    /// Largest deficit of the profile (a fraction, `1 - min U`) at `x_r` radii downstream:
    /// the strength of the wake's self-induced motion. Default: scan r up to 1.5 R.
    fn max_deficit(&self, x_r: f64, ct: f64) -> f64 {
        (0..=30)
            .map(|i| self.deficit(x_r, ct, 0.05 * i as f64).0)
            .fold(0.0, f64::max)
    }
}
