//! `sim boxes`: a pool of Mann boxes, generated or reused from the cache.

use crate::inflow::GridArgs;
use std::path::PathBuf;
use wakesteer_plot::progress::bar;
use wakesteer_sim::mann::MannParams;
use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::validate;

/// Generate (or reuse) a pool of Mann boxes.
#[derive(clap::Args)]
pub struct BoxesArgs {
    /// Number of boxes.
    #[arg(long, default_value_t = 60)]
    count: usize,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "boxes")]
    out: PathBuf,
    #[command(flatten)]
    grid: GridArgs,
    /// Wind speed, m/s.
    #[arg(long, default_value_t = 10.0)]
    ws: f64,
    /// Turbulence intensity.
    #[arg(long, default_value_t = 0.05)]
    ti: f64,
}

impl BoxesArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let BoxesArgs {
            count,
            seed,
            out,
            grid,
            ws,
            ti,
        } = self;
        validate::wind_speed("--ws", ws)?;
        validate::turbulence_intensity("--ti", ti)?;
        let spec = BoxSpec {
            grid: grid.box_grid()?,
            mann: MannParams::default(),
            ti,
            ws_ms: ws,
        };
        let pb = bar(count as u64, "boxes");
        let (mut made, mut reused) = (0, 0);
        for k in 0..count as u64 {
            let (_, generated) = pool::get_or_generate(&out, &spec, seed + k)?;
            if generated {
                made += 1
            } else {
                reused += 1
            }
            pb.inc(1);
        }
        pb.finish_and_clear();
        println!("{}: {made} generated, {reused} reused", out.display());
        Ok(())
    }
}
