//! Superposition models: how the deficits of several wakes combine at a point.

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
