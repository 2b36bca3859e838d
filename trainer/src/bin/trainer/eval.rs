//! `trainer eval`: a run's blob through the runtime against the greedy baseline on an unseen
//! box (a generated pool seed or a box file).

use crate::resolve_run;
use std::path::{Path, PathBuf};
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
    /// Several generated boxes, e.g. `1000-1002,2000-2003`: each evaluated as with
    /// `--box-seed`, then one table of them (`<run>/eval-boxes.md`): how often the policy
    /// keeps its limit and the yaw caps, not only on one box.
    #[arg(long, conflicts_with_all = ["box_file", "box_seed"])]
    box_seeds: Option<String>,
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
            box_seeds,
            duration,
            analysis_from,
            policy,
        } = self;
        let run = resolve_run(run)?;
        let (cfg, _) = Config::load(&run.join("config.toml"))?;
        let blob = Blob::new(&run, &cfg, policy);
        if let Some(list) = box_seeds {
            let seeds = wakesteer_trainer::reproduce::parse_seed_list("--box-seeds", &list)?;
            return several_boxes(&blob, &seeds, duration, analysis_from);
        }
        let (turb, seed_used) = match &box_file {
            Some(p) => (wakesteer_sim::TurbulenceBox::open(p, true)?.shared(), None),
            None => {
                eval::check_unseen_box(&cfg, box_seed)?;
                (train::pool_box(&cfg, box_seed)?, Some(box_seed))
            }
        };
        let dir = eval::eval_dir_name(box_file.as_deref(), box_seed);
        let (out, _, table) = blob.evaluate(&dir, turb, seed_used, duration, analysis_from)?;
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

/// The blob to evaluate: the run's `policy.bin`, or `--policy`'s, whose file stem then
/// names the result folders (`<dir>-<stem>`).
struct Blob<'a> {
    run: &'a Path,
    cfg: &'a Config,
    path: PathBuf,
    stem: Option<String>,
}

impl<'a> Blob<'a> {
    fn new(run: &'a Path, cfg: &'a Config, policy: Option<PathBuf>) -> Self {
        let stem = policy.as_ref().map(|p| {
            eval::dir_safe(
                &p.file_stem()
                    .map_or("policy".into(), |s| s.to_string_lossy()),
            )
        });
        let path = policy.unwrap_or_else(|| run.join("policy.bin"));
        Blob {
            run,
            cfg,
            path,
            stem,
        }
    }

    /// `name` with the blob's stem appended when it is not the run's own.
    fn named(&self, name: &str) -> String {
        match &self.stem {
            Some(s) => format!("{name}-{s}"),
            None => name.to_string(),
        }
    }

    /// Evaluate on `turb` into `<run>/<dir>[-<stem>]/` (summaries, time series, figures and
    /// `summary.md`): that folder, the summary and its Markdown.
    fn evaluate(
        &self,
        dir: &str,
        turb: std::sync::Arc<wakesteer_sim::TurbulenceBox>,
        seed_used: Option<u64>,
        duration: f64,
        analysis_from: f64,
    ) -> anyhow::Result<(PathBuf, eval::EvalSummary, String)> {
        let out = self.run.join(self.named(dir));
        let s = eval::evaluate(self.cfg, &self.path, turb, duration, analysis_from, &out)?;
        let table = s.markdown(self.run, seed_used, duration, analysis_from, self.cfg);
        std::fs::write(out.join("summary.md"), &table)?;
        Ok((out, s, table))
    }
}

/// `--box-seeds`: each box as `--box-seed` evaluates it (same folders), then the table.
fn several_boxes(
    blob: &Blob<'_>,
    seeds: &[u64],
    duration: f64,
    analysis_from: f64,
) -> anyhow::Result<()> {
    for &seed in seeds {
        eval::check_unseen_box(blob.cfg, seed)?;
    }
    let mut rows = Vec::with_capacity(seeds.len());
    for &seed in seeds {
        let turb = train::pool_box(blob.cfg, seed)?;
        let dir = eval::eval_dir_name(None, seed);
        let (_, s, _) = blob.evaluate(&dir, turb, Some(seed), duration, analysis_from)?;
        eprintln!("box {seed}: {:+.2} %", 100.0 * s.power_gain);
        rows.push((seed, s));
    }
    let table = format!(
        "# {} on {} unseen boxes\n\n{} s each from the developed flow, analysis from {} s; \
         per box in `eval-box<seed>/`.\n\n{}",
        blob.path.display(),
        seeds.len(),
        duration,
        analysis_from,
        eval::boxes_markdown(&rows, blob.cfg.env.delta_max.pct())
    );
    let path = blob.run.join(format!("{}.md", blob.named("eval-boxes")));
    std::fs::write(&path, &table)?;
    print!("{table}");
    println!("\nwrote {}", path.display());
    Ok(())
}
