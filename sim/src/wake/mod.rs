//! The DWM wake model split into its parts, one file per kind, each a trait with one or more
//! implementations (as in PyWake and DYNAMIKS): deficit, deflection (self-induced wake
//! motion), superposition, added turbulence, rotor average. [`WakeModels`] chooses one of
//! each by name; `sim/tests/wake_models.rs` runs every implementation of a kind through the
//! same physical checks.

pub mod added_turbulence;
pub mod deficit;
pub mod deflection;
pub mod models;
pub mod rotor_average;
pub mod superposition;

pub use added_turbulence::{AddedTurbulence, MadsenAddedTurbulence};
pub use deficit::{ainslie, AinslieDeficit, DeficitModel};
pub use deflection::{DeflectionModel, HillVortex, Jimenez, NoDeflection, ParticleMotionInput};
pub use models::{
    AddedTurbulenceKind, DeficitKind, DeflectionKind, RotorAverageKind, SuperpositionKind,
    WakeModels, WakeParts,
};
pub use rotor_average::{CentrePoint, RotorAverage, SevenPoint};
pub use superposition::{LinearSum, SquaredSum, Superposition};
