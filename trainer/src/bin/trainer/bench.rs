//! `trainer bench`: training throughput of a config and its projected wall time.

use std::path::PathBuf;
use wakesteer_trainer::bench;
use wakesteer_trainer::config::Config;

/// Training throughput with updates for a config (paper: 3 agents x 15 envs) and the
/// projected wall time of its full run.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// TOML config.
    #[arg(long, default_value = "configs/paper.toml")]
    config: PathBuf,
    /// Environment steps timed after learning starts.
    #[arg(long, default_value_t = 3000)]
    steps: usize,
    /// Environment steps timed per DEL estimator (single environment, no updates).
    #[arg(long, default_value_t = 200)]
    env_steps: usize,
    /// Skip the training throughput with the rainflow estimator.
    #[arg(long)]
    no_rainflow_training: bool,
    /// Python with torch for the PyTorch baseline (default: the venv that
    /// scripts/setup-torch-python.sh makes, if it exists).
    #[arg(long)]
    python: Option<PathBuf>,
    /// Skip the PyTorch baseline.
    #[arg(long)]
    no_pytorch: bool,
    /// Skip the native-kernel child process.
    #[arg(long)]
    no_native: bool,
    /// Print "<steps/s> <update ms>" only: what the native-kernel child runs.
    #[arg(long, hide = true)]
    native_child: bool,
}

impl BenchArgs {
    pub fn run(self) -> anyhow::Result<()> {
        if self.native_child {
            let (cfg, _) = Config::load(&self.config)?;
            println!("{}", bench::native_line(&cfg, self.steps)?);
            return Ok(());
        }
        let default_py = std::env::var_os("HOME")
            .map(|h| PathBuf::from(h).join(".cache/wakesteer/torch-py-venv/bin/python"))
            .filter(|p| p.exists());
        let opts = bench::BenchOptions {
            config: self.config,
            steps: self.steps,
            env_steps: self.env_steps,
            rainflow_training: !self.no_rainflow_training,
            python: if self.no_pytorch {
                None
            } else {
                self.python.or(default_py)
            },
            pytorch_script: PathBuf::from("scripts/bench_sac_pytorch.py"),
            native: !self.no_native,
        };
        print!("{}", bench::run(&opts)?);
        Ok(())
    }
}
