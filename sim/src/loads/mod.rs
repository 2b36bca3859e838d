//! Loads: the blade-root flapwise moment model, rainflow counting and DEL, and the
//! sector-averaged DEL surrogate evaluated in pure Rust.

pub mod blade;
pub mod cases;
pub mod check;
pub mod farm_cases;
pub mod rainflow;
pub mod sliding;
pub mod surrogate;

pub use blade::{BladeModel, FlapLoads};
pub use rainflow::{
    damage_equivalent_load, rainflow, RainflowCounter, N_REF_10MIN, WOHLER_M_BLADE,
};
pub use sliding::{FarmLoads, SlidingDel};

/// The paper's max-to-max DEL increase, percent points: `100 (max_i DEL_agent,i /
/// max_i DEL_baseline,i - 1)`; 0 when the baseline has no positive DEL or the agents' is not
/// finite. The reward, the evaluation and the surrogate check all use this one definition.
pub fn max_to_max_delta_pct(agent: &[f64], baseline: &[f64]) -> f64 {
    let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (da, db) = (max(agent), max(baseline));
    if db > 0.0 && da.is_finite() {
        100.0 * (da / db - 1.0)
    } else {
        0.0
    }
}
