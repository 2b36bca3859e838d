//! `trainer train` and `trainer plot`: a run trained from a config (flags override it), and
//! its training curves drawn.

use crate::resolve_run;
use std::path::PathBuf;
use wakesteer_trainer::config::{Config, DeltaMax};
use wakesteer_trainer::train;

/// Train I-SAC agents (one per turbine) in the simulated farm.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// TOML config (configs/paper.toml, configs/quick.toml).
    #[arg(long)]
    config: PathBuf,
    /// DEL-increase limit in percent points, or "none" (overrides the config).
    #[arg(long)]
    delta_max: Option<DeltaMax>,
    /// Seed (overrides the config).
    #[arg(long)]
    seed: Option<u64>,
    /// Run folder (default runs/<config name>-s<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in --out from its last checkpoint (after a kill).
    #[arg(long)]
    resume: bool,
}

impl TrainArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let TrainArgs {
            config,
            delta_max,
            seed,
            out,
            resume,
        } = self;
        let (mut cfg, _) = Config::load(&config)?;
        if let Some(d) = delta_max {
            cfg.env.delta_max = d;
        }
        if let Some(s) = seed {
            cfg.train.seed = s;
        }
        // The flags went around Config::load's check: the same ranges apply to them.
        cfg.validate()?;
        for w in cfg.warnings() {
            eprintln!("warning: {w}");
        }
        let name = config.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
        let out = out.unwrap_or_else(|| PathBuf::from(format!("runs/{name}-s{}", cfg.train.seed)));
        let text = toml::to_string(&cfg)?;
        let text = format!("# resolved from {}\n{text}", config.display());
        let t0 = std::time::Instant::now();
        let policy = train::train(&cfg, &text, &out, resume)?;
        println!(
            "trained {} environment steps in {:.0} s; wrote {} and {}",
            cfg.train.total_steps,
            t0.elapsed().as_secs_f64(),
            out.join("metrics.csv").display(),
            policy.display()
        );
        Ok(())
    }
}

/// Draw a run's training curves (metrics.csv -> training.png).
#[derive(clap::Args)]
pub struct PlotArgs {
    /// Run folder (default: the latest in runs/).
    #[arg(long)]
    run: Option<PathBuf>,
}

impl PlotArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let PlotArgs { run } = self;
        let run = resolve_run(run)?;
        train::plot_metrics(&run.join("metrics.csv"), &run.join("training.png"))?;
        println!("wrote {}", run.join("training.png").display());
        Ok(())
    }
}
