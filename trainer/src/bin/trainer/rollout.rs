//! `trainer rollout`: one episode with given actions, observations and rewards as bits (the
//! reference the Python package is checked against).

use anyhow::Context;
use std::path::PathBuf;
use wakesteer_trainer::config::Config;

/// Step one episode with given actions and write observations and rewards as bits.
#[derive(clap::Args)]
pub struct RolloutArgs {
    /// TOML config.
    #[arg(long)]
    config: PathBuf,
    /// Reset seed (chooses the pool box as the Python environment's `reset(seed=...)`).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// CSV of actions: one row per control interval, one column per agent, no header.
    #[arg(long)]
    actions: PathBuf,
    /// Output CSV.
    #[arg(long)]
    out: PathBuf,
}

impl RolloutArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let (cfg, _) = Config::load(&self.config)?;
        let text = std::fs::read_to_string(&self.actions)
            .with_context(|| self.actions.display().to_string())?;
        let actions: Vec<Vec<f32>> = text
            .lines()
            .filter(|l| !l.trim().is_empty())
            .enumerate()
            .map(|(k, l)| {
                l.split(',')
                    .map(|v| v.trim().parse::<f32>())
                    .collect::<Result<Vec<_>, _>>()
                    .with_context(|| format!("{} line {}", self.actions.display(), k + 1))
            })
            .collect::<anyhow::Result<_>>()?;
        let csv = wakesteer_trainer::episodes::rollout_csv(&cfg, self.seed, &actions)?;
        std::fs::write(&self.out, csv).with_context(|| self.out.display().to_string())?;
        Ok(())
    }
}
