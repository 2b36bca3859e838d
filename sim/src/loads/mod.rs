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
