//! wakesteer-trainer: the multi-agent wake-steering environment, the DEL surrogate fit, I-SAC
//! training and evaluation, and the paper's study (`reproduce`, with the static-yaw
//! reference). The `trainer` binary is the CLI.

pub mod bench;
pub mod config;
pub mod env;
pub mod eval;
pub mod reproduce;
pub mod reward;
pub mod sac;
pub mod static_yaw;
pub mod surrogate;
pub mod train;
