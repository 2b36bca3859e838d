//! `trainer eval`: a run's blob through the runtime against the greedy baseline on an unseen
//! box (a generated pool seed or a box file).

use crate::resolve_run;
use std::path::PathBuf;
use wakesteer_trainer::config::Config;
use wakesteer_trainer::{eval, train};

/// Evaluate a trained run through the runtime against the greedy baseline on an unseen box.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Run folder (default: the latest in runs/).
    #[arg(long)]
    run: Option<PathBuf>,
    /// A wakesteer box file to evaluate on.
    #[arg(long = "box")]
    box_file: Option<PathBuf>,
    /// Seed of a generated evaluation box (default 1000: outside the training pool).
    #[arg(long, default_value_t = 1000)]
    box_seed: u64,
    /// Simulated time, s.
    #[arg(long, default_value_t = 3000.0)]
    duration: f64,
    /// Start of the analysis region, s.
    #[arg(long, default_value_t = 1000.0)]
    analysis_from: f64,
    /// Another blob of the run to evaluate (a validation candidate, `last_policy.bin`)
    /// instead of its `policy.bin`; the results go to `<run>/eval-<box>-<blob stem>/`.
    #[arg(long)]
    policy: Option<PathBuf>,
}

impl EvalArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let EvalArgs {
            run,
            box_file,
            box_seed,
            duration,
            analysis_from,
            policy,
        } = self;
        let run = resolve_run(run)?;
        let (cfg, _) = Config::load(&run.join("config.toml"))?;
        let mut dir = eval::eval_dir_name(box_file.as_deref(), box_seed);
        if let Some(p) = &policy {
            let stem = p
                .file_stem()
                .map_or("policy".into(), |s| s.to_string_lossy());
            dir = format!("{dir}-{}", eval::dir_safe(&stem));
        }
        let out = run.join(dir);
        let blob = policy.unwrap_or_else(|| run.join("policy.bin"));
        let (turb, seed_used) = match box_file {
            Some(p) => (wakesteer_sim::TurbulenceBox::open(&p, true)?.shared(), None),
            None => {
                eval::check_unseen_box(&cfg, box_seed)?;
                (train::pool_box(&cfg, box_seed)?, Some(box_seed))
            }
        };
        let s = eval::evaluate(&cfg, &blob, turb, duration, analysis_from, &out)?;
        let table = s.markdown(&run, seed_used, duration, analysis_from, &cfg);
        std::fs::write(out.join("summary.md"), &table)?;
        print!("{table}");
        println!(
            "\nwrote {}, {}, {}, {}, {} and {}",
            out.join("summary.md").display(),
            out.join("summary.toml").display(),
            out.join("timeseries.csv").display(),
            out.join("eval.png").display(),
            out.join("del_timeseries.png").display(),
            out.join("del_histogram.png").display()
        );
        Ok(())
    }
}
