//! wakesteer-trainer: the multi-agent wake-steering environment, the DEL surrogate fit, I-SAC
//! training and evaluation, and the paper's study (`reproduce`, with the static-yaw
//! reference). The `trainer` binary is the CLI.

// Without libtorch (`default-features = false`): the environment, its config, reward and
// episodes, evaluation through the runtime, and the static-yaw search; the Python package
// builds on these.
pub mod actions;
pub mod config;
pub mod env;
pub mod episodes;
pub mod error;
pub mod eval;
pub mod lagrangian;
pub mod metrics;
pub mod objective;
pub mod reward;
pub mod static_yaw;

// Learning, with libtorch (feature `torch`, on by default).
#[cfg(feature = "torch")]
pub mod adam;
#[cfg(feature = "torch")]
pub mod bench;
#[cfg(feature = "torch")]
pub mod checkpoint;
#[cfg(feature = "torch")]
pub mod replay;
#[cfg(feature = "torch")]
pub mod reproduce;
#[cfg(feature = "torch")]
pub mod sac;
#[cfg(feature = "torch")]
pub mod surrogate;
#[cfg(feature = "torch")]
pub mod train;

pub use error::{Error, Result};

/// Make libtorch's CPU arithmetic the same on every x86-64 machine with AVX2: MKL's
/// conditional numerical reproducibility (`MKL_CBWR=AVX2`), set before the first libtorch
/// call unless the user set `MKL_CBWR` or `WAKESTEER_NATIVE_KERNELS=1`. MKL otherwise picks
/// its kernels by CPU (AVX-512 here), and training diverges bit by bit between machines;
/// libtorch's own element-wise kernels did not change a result here when capped
/// (`ATEN_CPU_CAPABILITY=avx2`), so only MKL is set. Call it first thing in `main`.
pub fn portable_kernels() {
    if std::env::var_os("MKL_CBWR").is_none()
        && std::env::var_os("WAKESTEER_NATIVE_KERNELS").is_none()
    {
        std::env::set_var("MKL_CBWR", "AVX2");
    }
}
