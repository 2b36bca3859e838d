//! Time the batched SAC update of the paper's agents alone (no environments), the loop to
//! run under `perf record` when looking for where an update's time goes:
//!
//! ```text
//! source scripts/libtorch-env.sh
//! cargo build --release -p wakesteer-trainer --example update_profile
//! GOMP_SPINCOUNT=20000 target/release/examples/update_profile --threads 1 --updates 200 --no-rate
//! ```
//!
//! Without `--no-rate` it also measures the Rust products' 256^3 rate before each timing and
//! prints the update's efficiency against it (what `trainer bench` reports); under `perf`
//! that product would be counted in the tile's share, hence the flag.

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
    /// Updates per timing (five timings, the median is printed).
    #[arg(long, default_value_t = 200)]
    updates: usize,
    /// With a twin cost critic per agent (the Lagrangian method).
    #[arg(long)]
    cost_critics: bool,
    /// Time the update alone, without the 256^3 rate between the timings (for `perf`).
    #[arg(long)]
    no_rate: bool,
}

fn main() -> anyhow::Result<()> {
    wakesteer_trainer::portable_kernels();
    wakesteer_trainer::keep_freed_tensors_in_the_heap();
    let args = Args::parse();
    let (cfg, _) = wakesteer_trainer::config::Config::load(&args.config)?;
    // The Rust products' 256^3 rate with the same threads, measured in turn with the
    // update's timings (what `trainer bench` reports the update against).
    let threads = args.threads.max(1) as usize;
    let no_rate = args.no_rate;
    let mut rate = || {
        if no_rate {
            Vec::new()
        } else {
            vec![wakesteer_trainer::gemm_rate::rust_gemm_gflops(
                256, threads, 0.3,
            )]
        }
    };
    let (s, rates) = wakesteer_trainer::bench::update_secs_between(
        &cfg,
        args.cost_critics,
        args.threads,
        args.updates,
        5,
        &mut rate,
    )?;
    // The issue-19 ratio: GEMM FLOPs over the time, against that rate.
    let flops = wakesteer_trainer::gemm_rate::sac_update_flops(
        wakesteer_export::runtime::OBS_DIM as i64,
        cfg.sac.hidden,
        cfg.sac.batch_size as i64,
        cfg.sac.policy_frequency,
        if args.cost_critics { 4 } else { 2 },
    )
    .total(false) as f64
        * cfg.env.n_turbines as f64;
    let Some(&rate) = rates.first() else {
        println!(
            "{:.3} ms per update of all {} agents ({} libtorch thread(s)): {:.1} GFLOP/s",
            s * 1e3,
            cfg.env.n_turbines,
            args.threads,
            flops / s / 1e9
        );
        return Ok(());
    };
    println!(
        "{:.3} ms per update of all {} agents ({} libtorch thread(s)): {:.1} GFLOP/s, {:.0} % of \
         the Rust 256^3 rate ({:.1} GFLOP/s)",
        s * 1e3,
        cfg.env.n_turbines,
        args.threads,
        flops / s / 1e9,
        100.0 * flops / s / 1e9 / rate,
        rate
    );
    Ok(())
}
