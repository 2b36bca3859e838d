//! wakesteer runtime: turns SCADA samples into yaw-offset commands on the turbine.
//!
//! `#![no_std]`, no `alloc`, no `unsafe`, and no panic paths in [`Policy::from_bytes`] or
//! [`Controller::step`] (checked at link time by `firmware-example`'s `nopanic-check`).
//!
//! Data flow on the turbine, once per control interval:
//! SCADA sample -> validity check -> sliding means ([`observation`]) -> scaling to [-1, 1]
//! -> deterministic actor ([`actor`]) -> setpoint -> yaw range and rate limit ([`controller`]).
//!
//! The blob format is documented in `docs/blob-format.md`; its schema types live in [`blob`].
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
pub mod observation;

pub use actor::{Activation, ActorView, LayerView};
pub use blob::{BlobError, BlobHeader, Policy, FORMAT_VERSION, MAGIC};
pub use controller::{Controller, ControllerError, ScadaSample, Status, YawCommand};
pub use observation::{ObsRange, ObservationWindows, OBS_DIM};

/// Largest layer width the runtime is compiled for (the paper's actor is 6-256-256-1).
pub const MAX_WIDTH: usize = 256;
/// Largest number of dense layers per actor.
pub const MAX_LAYERS: usize = 4;
/// Largest number of actors (turbines) in one blob.
pub const MAX_ACTORS: usize = 16;
/// Largest sliding-window length, in control steps.
pub const MAX_WINDOW: usize = 64;
