//! wakesteer-trainer: learning yaw policies in the environment of `wakesteer-env`: I-SAC
//! (one SAC agent per turbine, libtorch through tch), the training loop with its
//! checkpoints, the learning signal (penalty or Lagrangian), the DEL surrogate fit, the
//! throughput bench and the paper's study (`reproduce`). The `trainer` binary is the CLI.
//!
//! The environment, its config, episodes, reward, evaluation and static-yaw search live in
//! `wakesteer-env` (no libtorch); they are re-exported here under their old paths
//! (`wakesteer_trainer::config`, `::env`, `::eval`, ...).

pub use wakesteer_env::{actions, config, env, episodes, eval, reward, static_yaw};

pub mod adam;
pub mod bench;
pub mod best_probe;
pub mod checkpoint;
pub mod error;
pub mod fma_gemm;
pub mod gemm_rate;
mod group_kernels;
pub mod group_mlp;
pub mod lagrangian;
pub mod metrics;
pub mod objective;
mod omp_team;
pub mod product_timing;
pub mod replay;
pub mod reproduce;
pub mod sac;
pub mod surrogate;
pub mod train;
pub mod validation;
pub mod warm_start;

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

/// Keep libtorch's freed tensors in the process's heap instead of handing them back to the
/// kernel: glibc serves blocks over 128 KiB (a 256 x 256 f32 activation is 256 KiB) with
/// `mmap` and trims the heap top on free, so every such tensor of every update page-faults
/// its memory in afresh. Measured here: 6 products of 256^3 took 2.76 ms with the defaults
/// and 2.07 ms with the heap kept, one update of three agents 43.9 ms and 37.5 ms. Call it
/// first thing in `main`; memory use grows by at most the largest working set, which is
/// reused.
pub fn keep_freed_tensors_in_the_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes glibc's allocation thresholds; it is called before any
    // other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
    }
}

/// libgomp's spin count for the trainer's process, unless the user set `GOMP_SPINCOUNT` or
/// `OMP_WAIT_POLICY`: how long libtorch's OpenMP threads spin after a parallel region
/// before they sleep (one spin is about 18 ns here). The environments step on the same
/// team as the update (`omp_team::map_on_team`), so nothing else needs the cores between
/// the loop's regions, and 3,000,000 spins (about 50 ms) keep the team awake through every
/// gap of a vector step while still letting it sleep through checkpoints: 1.10-1.14x the
/// environment steps/s of 20,000 spins in alternated 30,000-step paper runs
/// (`docs/trainer.md`, *Stepping on the team*). 20,000 was right while the environments
/// stepped on threads of their own, which the spinning team kept from the cores (364
/// environment steps/s with libgomp's default of 300,000 then, 438 and 472 with 20,000);
/// it still is for `train.overlap_updates`, whose stepping thread runs beside the team
/// (set `GOMP_SPINCOUNT=20000` for such runs: 1.12-1.16x there).
pub const GOMP_SPINCOUNT: &str = "3000000";

/// libgomp reads its settings when libtorch is loaded, before `main`: so `main` sets
/// [`GOMP_SPINCOUNT`] and replaces the process with itself, once (a marker variable stops a
/// second time). Returns only if nothing had to change or the exec failed (then the run goes
/// on with libgomp's defaults, which changes speed, never results).
pub fn tune_openmp() {
    if std::env::var_os("GOMP_SPINCOUNT").is_some()
        || std::env::var_os("OMP_WAIT_POLICY").is_some()
        || std::env::var_os("WAKESTEER_OPENMP_TUNED").is_some()
    {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        if let Ok(exe) = std::env::current_exe() {
            let err = std::process::Command::new(exe)
                .args(std::env::args_os().skip(1))
                .env("GOMP_SPINCOUNT", GOMP_SPINCOUNT)
                .env("WAKESTEER_OPENMP_TUNED", "1")
                .exec();
            eprintln!(
                "warning: could not restart with GOMP_SPINCOUNT set ({err}); libgomp defaults"
            );
        }
    }
}
