//! Print, in one run, the SAC update's FLOP count, this machine's f32 GEMM rate through tch,
//! and the CleanRL-style PyTorch update's time, so the three compare under the same load:
//!
//! ```text
//! source scripts/libtorch-env.sh
//! MKL_CBWR=AVX2 cargo run --release -p wakesteer-trainer --example gemm_rate -- \
//!     --python "$(scripts/setup-torch-python.sh)"
//! ```
//!
//! `MKL_CBWR` is read by MKL once per process, so compare kernel choices across runs (the
//! PyTorch child inherits this process's environment).

use clap::Parser;
use std::path::PathBuf;
use wakesteer_trainer::gemm_rate::{gemm_gflops, pytorch_baseline, sac_update_flops};

#[derive(Parser)]
struct Args {
    /// GEMM size n (n x n times n x n).
    #[arg(long, default_value_t = 256)]
    n: i64,
    /// Thread counts to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Seconds of timed GEMMs per thread count.
    #[arg(long, default_value_t = 3.0)]
    min_secs: f64,
    /// The Python for the PyTorch baseline (scripts/setup-torch-python.sh); none: skip it.
    #[arg(long)]
    python: Option<PathBuf>,
    /// The baseline script.
    #[arg(long, default_value = "scripts/bench_sac_pytorch.py")]
    script: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let cbwr = std::env::var("MKL_CBWR").unwrap_or_else(|_| "(unset: native)".into());
    println!("MKL_CBWR={cbwr}  loadavg {}", load.trim());
    for critics in [2, 4] {
        let f = sac_update_flops(6, 256, 256, 2, critics);
        println!(
            "flops per agent update (obs 6, hidden 256, batch 256, pf 2, {critics} critics): \
             critic {} actor {} (without critic weight grads {}) entropy {} total {} ({})",
            f.critic_phase(),
            f.actor_phase(true),
            f.actor_phase(false),
            f.entropy_phase(),
            f.total(true),
            f.total(false)
        );
    }
    for &t in &args.threads {
        let g = gemm_gflops(args.n, t, args.min_secs);
        println!(
            "gemm {n}^3 f32, {t} thread(s): {g:.1} GFLOP/s (median)",
            n = args.n
        );
    }
    if let Some(py) = &args.python {
        for &t in &args.threads {
            let p = pytorch_baseline(py, &args.script, t, &[])?;
            println!(
                "pytorch {} ({} threads, MKL_CBWR {:?}, capability {}): {:.3} ms per agent \
                 update median, {:.3} mean, repeats {:?}, {:.1} GFLOP/s",
                p.torch_version,
                p.threads,
                p.mkl_cbwr,
                p.cpu_capability,
                p.ms_median,
                p.ms_mean,
                p.ms_repeats
                    .iter()
                    .map(|x| (x * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>(),
                p.gflops
            );
        }
    }
    Ok(())
}
