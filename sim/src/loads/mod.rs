//! Loads: the blade-root flapwise moment model, rainflow counting and DEL, and the
//! sector-averaged DEL surrogate evaluated in pure Rust.

pub mod blade;
pub mod cases;
pub mod rainflow;
pub mod surrogate;

pub use blade::{BladeModel, FlapLoads};
pub use rainflow::{damage_equivalent_load, rainflow, N_REF_10MIN, WOHLER_M_BLADE};
