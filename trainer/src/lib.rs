//! wakesteer-trainer: the multi-agent wake-steering environment, the DEL surrogate fit, and
//! (with the trainer issue) I-SAC training and evaluation. The `trainer` binary is the CLI.

pub mod bench;
pub mod config;
pub mod env;
pub mod eval;
pub mod reward;
pub mod sac;
pub mod surrogate;
pub mod train;
