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
//! that product would be counted in the tile's share, hence the flag. `--by-product` tallies
//! the update's matrix products by shape (`product_timing`) and prints each one's rate.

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
    /// Also tally the update's matrix products by shape and print their rates
    /// (`product_timing`; with the rate between timings off, as for `--no-rate`).
    #[arg(long)]
    by_product: bool,
}

fn main() -> anyhow::Result<()> {
    wakesteer_trainer::portable_kernels();
    wakesteer_trainer::keep_freed_tensors_in_the_heap();
    let args = Args::parse();
    let (cfg, _) = wakesteer_trainer::config::Config::load(&args.config)?;
    // The Rust products' 256^3 rate with the same threads, measured in turn with the
    // update's timings (what `trainer bench` reports the update against).
    let threads = args.threads.max(1) as usize;
    let no_rate = args.no_rate || args.by_product;
    if args.by_product {
        wakesteer_trainer::product_timing::enable();
    }
    let mut rate = || {
        if no_rate {
            Vec::new()
        } else {
            vec![
                wakesteer_trainer::gemm_rate::rust_gemm_gflops(256, threads, 0.3),
                wakesteer_trainer::gemm_rate::rust_grouped_gemm_gflops(256, 6, threads, 0.3),
            ]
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
    if args.by_product {
        wakesteer_trainer::product_timing::disable();
        let rows = wakesteer_trainer::product_timing::snapshot();
        let secs: f64 = rows.iter().map(|(_, e)| e.secs).sum();
        let calls = rows.iter().map(|(_, e)| e.calls).max().unwrap_or(0);
        print!("{}", wakesteer_trainer::product_timing::markdown(&rows));
        println!(
            "(the tallies include the warm-up updates; the products took {:.1} s in all, \
             {calls} calls of the most frequent shape)",
            secs
        );
    }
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
    let grouped = rates.get(1).copied().unwrap_or(f64::NAN);
    println!(
        "{:.3} ms per update of all {} agents ({} libtorch thread(s)): {:.1} GFLOP/s, {:.0} % of \
         the Rust 256^3 rate ({:.1} GFLOP/s), {:.0} % of their rate on six groups of 256^3 \
         with the operands in L3 ({:.1} GFLOP/s)",
        s * 1e3,
        cfg.env.n_turbines,
        args.threads,
        flops / s / 1e9,
        100.0 * flops / s / 1e9 / rate,
        rate,
        100.0 * flops / s / 1e9 / grouped,
        grouped
    );
    Ok(())
}
