//! wakesteer-env: the multi-agent wake-steering environment of the paper, without libtorch.
//! One agent per turbine observes its own inflow (the runtime's six observation windows)
//! and commands its yaw offset; the reward is the farm's power gain over a greedy twin farm
//! in the same turbulence, less a penalty when the DEL increase Delta (percent points) goes
//! over Delta_max.
//!
//! - [`config`]: the run file's schema (TOML): `[env]` drives this crate; `[sac]`, `[train]`
//!   and `[lagrangian]` are the trainer's, parsed here so that every reader of a run file
//!   (the trainer, the Python package) refuses the same typos and ranges.
//! - [`env`](mod@env): [`FarmEnv`], the two farms (agents' and greedy) stepped per control interval.
//! - [`actions`]: which actions and steps are valid.
//! - [`reward`]: the paper's shaped reward from power and Delta.
//! - [`episodes`]: the pool of turbulence boxes and which box an episode runs in.
//! - [`baseline_replay`]: the greedy farm of a box's episode, recorded once and replayed.
//! - [`eval`]: a blob evaluated through the runtime's controller against the greedy farm.
//! - [`static_yaw`]: the static-yaw reference (a grid search over fixed offsets).
//!
//! Stages: `wakesteer-sim` (physics) -> this crate -> `wakesteer-trainer` (learning) ->
//! `wakesteer-export` -> `wakesteer-runtime`; the Python package binds this crate.

pub mod actions;
pub mod baseline_replay;
pub mod config;
pub mod env;
pub mod episodes;
pub mod error;
pub mod eval;
pub mod reward;
pub mod static_yaw;

pub use config::Config;
pub use env::{EnvError, FarmEnv, StepResult};
pub use error::{Error, Result};
