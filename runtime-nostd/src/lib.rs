//! wakesteer runtime: turns SCADA samples into yaw-offset commands on the turbine.
//!
//! `#![no_std]`, no `alloc`, no `unsafe`, and no panic paths in [`Policy::from_bytes`] or
//! [`Controller::step`] (checked at link time by `firmware-example`'s `nopanic-check`).
//!
//! Data flow on the turbine, once per control interval:
//! SCADA sample -> validity check -> sliding means ([`observation`]) -> scaling to [-1, 1]
//! -> deterministic actor ([`actor`]) -> setpoint -> dead band ([`yaw_deadband`]) -> yaw
//! range and rate limit ([`controller`]).
//!
//! The blob format (v2, and v1 still read) is documented in `docs/blob-format.md`; its
//! schema types live in [`blob`], its kind and provenance codes in [`kind`].
//! All arithmetic is plain f32 `+ - * /` plus `libm`, in one fixed order, so the host and a
//! Cortex-M4F compute the same bits.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

#[cfg(target_endian = "big")]
compile_error!("wakesteer-runtime reads little-endian f32 weights in place; big-endian targets are not supported");

pub mod actor;
pub mod blob;
pub mod controller;
pub mod kind;
pub mod observation;
pub mod yaw_deadband;

pub use actor::{Activation, ActorView, LayerView};
pub use blob::{BlobError, BlobHeader, Policy, FORMAT_V1, FORMAT_V2, FORMAT_VERSION, MAGIC};
pub use controller::{Controller, ControllerError, ScadaSample, Status, YawCommand};
pub use kind::{BlobKind, Source};
pub use observation::{ObsRange, ObservationWindows, OBS_DIM, YAW_FEATURES};
pub use yaw_deadband::YawDeadBand;

/// Largest layer width the runtime is compiled for (the paper's actor is 6-256-256-1).
pub const MAX_WIDTH: usize = 256;
/// Largest number of dense layers per actor.
pub const MAX_LAYERS: usize = 4;
/// Largest number of actors (turbines) in one blob.
pub const MAX_ACTORS: usize = 16;
/// Largest sliding-window length, in control steps.
pub const MAX_WINDOW: usize = 64;
