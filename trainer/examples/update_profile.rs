//! Time the batched SAC update of the paper's agents alone (no environments), the loop to
//! run under `perf record` when looking for where an update's time goes:
//!
//! ```text
//! source scripts/libtorch-env.sh
//! cargo build --release -p wakesteer-trainer --example update_profile
//! GOMP_SPINCOUNT=20000 target/release/examples/update_profile --threads 1 --updates 200
//! ```

use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
struct Args {
    /// Training config (its network and batch sizes and agent count are used).
    #[arg(long, default_value = "configs/paper.toml")]
    config: PathBuf,
    /// libtorch threads.
    #[arg(long, default_value_t = 1)]
    threads: i32,
    /// Updates per timing (three timings, the median is printed).
    #[arg(long, default_value_t = 200)]
    updates: usize,
    /// With a twin cost critic per agent (the Lagrangian method).
    #[arg(long)]
    cost_critics: bool,
}

fn main() -> anyhow::Result<()> {
    wakesteer_trainer::portable_kernels();
    wakesteer_trainer::keep_freed_tensors_in_the_heap();
    let args = Args::parse();
    let (cfg, _) = wakesteer_trainer::config::Config::load(&args.config)?;
    let s = wakesteer_trainer::bench::update_secs(
        &cfg,
        args.cost_critics,
        args.threads,
        args.updates,
        3,
    )?;
    println!(
        "{:.3} ms per update of all {} agents ({} libtorch thread(s))",
        s * 1e3,
        cfg.env.n_turbines,
        args.threads
    );
    Ok(())
}
