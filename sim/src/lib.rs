//! wakesteer-sim: a Dynamic Wake Meandering wind-farm simulator, pure Rust.
//!
//! - [`mann`]: Mann turbulence boxes (spectral tensor, FFT synthesis, seeded).
//! - [`turbulence_box`]: box storage, sampling, files (wakesteer and HAWC2 formats).
//! - [`wake`]: the wake model's parts (deficit, deflection, superposition, added turbulence,
//!   rotor average), one file per kind, chosen by name in [`WakeModels`].
//! - [`farm`]: the DWM farm that steps particles and turbines through a box.
//! - [`turbine`]: SWT-2.3-93 curves and the yaw actuator.
//! - [`sensors`]: rotor-sector inflow sensors with 10-minute sliding statistics.
//! - [`pool`]: cached boxes on disk.

pub mod bench;
pub mod farm;
pub mod layout;
pub mod loads;
pub mod mann;
pub mod parallel;
pub mod pool;
pub mod run;
pub mod sensors;
pub mod turbine;
pub mod turbulence_box;
pub mod validate;
pub mod wake;

/// The figures and the progress bar, now the `wakesteer-plot` crate (the old paths
/// `wakesteer_sim::plot` and `wakesteer_sim::progress`; feature `figures`).
#[cfg(feature = "figures")]
pub use wakesteer_plot::{self as plot, progress};

pub use farm::{box_width_warning, Farm, FarmConfig, FarmModels, FarmSpec, TurbineState};
pub use turbulence_box::{BoxGrid, BoxMeta, TurbulenceBox};
pub use wake::WakeModels;
