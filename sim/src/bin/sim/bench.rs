//! `sim bench`: simulated seconds per CPU-second, box generation, and the cost per layout.

use std::path::PathBuf;
use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::validate;

/// Benchmark: simulated seconds per CPU-second (one farm; agents' + baseline farm) and box generation.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Simulated seconds per measurement.
    #[arg(long, default_value_t = 3000.0)]
    duration: f64,
    /// Skip timing the 4096x64x64 box generation (use a 1024x64x64 box).
    #[arg(long)]
    no_box_gen: bool,
    /// Also time the DEL surrogate in this file.
    #[arg(long)]
    surrogate: Option<PathBuf>,
    /// Instead, the cost of one farm per layout (comma-separated presets or CSV files, e.g.
    /// row3,grid3x3,grid5x5,lillgrund): CPU per simulated second, per turbine, and the
    /// ratio to the first layout, in one run.
    #[arg(long, value_delimiter = ',')]
    layout: Vec<String>,
    /// Wind direction for --layout, deg.
    #[arg(long, default_value_t = 270.0)]
    wd: f64,
    /// Box cache for --layout (the paper's 4096x64x64 box, seed 1).
    #[arg(long)]
    cache: Option<PathBuf>,
}

impl BenchArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let BenchArgs {
            duration,
            no_box_gen,
            surrogate,
            layout,
            wd,
            cache,
        } = self;
        if !layout.is_empty() {
            validate::wind_direction("--wd", wd)?;
            let dir = cache.unwrap_or_else(pool::default_cache_dir);
            let (b, _) = pool::get_or_generate(&dir, &BoxSpec::paper(10.0, 0.05), 1)?;
            let spin_up = 900.0;
            let b = b.shared();
            let with =
                wakesteer_sim::bench::scaling(&layout, wd, spin_up, duration, true, b.clone())?;
            let without = wakesteer_sim::bench::scaling(&layout, wd, spin_up, duration, false, b)?;
            println!(
                "sim bench --layout (one farm, 10 m/s, TI 5 %, yaw 10 deg everywhere, wd {wd} deg, \
                 {duration} s simulated after {spin_up} s spin-up, one thread)"
            );
            print!(
                "{}",
                wakesteer_sim::bench::scaling_markdown(&with, &without)
            );
            return Ok(());
        }
        let s = surrogate
            .map(|p| wakesteer_sim::loads::surrogate::DelSurrogate::open(&p))
            .transpose()?;
        wakesteer_sim::bench::run(duration, !no_box_gen, s.as_ref());
        Ok(())
    }
}
