//! `trainer`: wakesteer's command line for policies.
//!
//! Subcommands: `train`, `eval` (through the runtime), `reproduce` (the paper's study), `export` (a trained run or synthetic actors),
//! `inspect` (validate a blob with the runtime's parser and summarise it), `scada-trace`
//! (a synthetic SCADA trace with faults, for replaying a policy on the firmware), and
//! `surrogate fit` (the DEL surrogate, tch). Each subcommand is an `Args` struct with a
//! `run()`; the work is in the library (`wakesteer_trainer`).

// The doc comments in this file are clap's `--help` text, which prints them as written:
// placeholders such as <out> must stay bare there, so rustdoc's HTML-tag check is off here.
#![allow(rustdoc::invalid_html_tags)]

use wakesteer_trainer::config::{Config, DeltaMax};
use wakesteer_trainer::{bench, eval, surrogate, train};

use anyhow::{anyhow, Context};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use wakesteer_export::{build_blob, summary, synthetic, trace, AlignedBytes, Policy};

#[derive(Parser)]
#[command(
    name = "trainer",
    version,
    about = "Train, evaluate, export and inspect wakesteer yaw policies"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train I-SAC agents (one per turbine) in the simulated farm.
    Train(TrainArgs),
    /// Evaluate a trained run through the runtime against the greedy baseline on an unseen box.
    Eval(EvalArgs),
    /// The paper's study: one run per (Delta_max, seed), each evaluated on the same unseen box,
    /// the static-yaw reference, and <out>/report.md. Resumable: finished runs are skipped,
    /// killed ones resume from their checkpoint.
    Reproduce(ReproduceArgs),
    /// Draw a run's training curves (metrics.csv -> training.png).
    Plot(PlotArgs),
    /// Training throughput with updates for a config (paper: 3 agents x 15 envs) and the
    /// projected wall time of its full run.
    Bench(BenchArgs),
    /// Write a policy blob for the runtime.
    Export(ExportArgs),
    /// Validate a policy blob and print its summary (non-zero exit if it is rejected).
    Inspect(InspectArgs),
    /// The sector-averaged DEL surrogate.
    Surrogate {
        #[command(subcommand)]
        command: SurrogateCommand,
    },
    /// Write a synthetic SCADA trace (with NaN, spikes and 359->1 deg wraps).
    ScadaTrace(ScadaTraceArgs),
    /// Step one episode with given actions and write the observations and rewards as bits
    /// (the reference the Python package is checked against).
    Rollout(RolloutArgs),
}

/// Step one episode with given actions and write observations and rewards as bits.
#[derive(clap::Args)]
struct RolloutArgs {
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
    fn run(self) -> anyhow::Result<()> {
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

/// Train I-SAC agents (one per turbine) in the simulated farm.
#[derive(clap::Args)]
struct TrainArgs {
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

/// Evaluate a trained run through the runtime against the greedy baseline on an unseen box.
#[derive(clap::Args)]
struct EvalArgs {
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
}

/// The paper's study: one run per (Delta_max, seed), each evaluated on the same unseen box,
/// the static-yaw reference, and <out>/report.md. Resumable: finished runs are skipped,
/// killed ones resume from their checkpoint.
#[derive(clap::Args)]
struct ReproduceArgs {
    /// Base TOML config.
    #[arg(long, default_value = "configs/paper.toml")]
    config: PathBuf,
    /// Delta_max values, pp or "none", comma-separated.
    #[arg(long, default_value = "10,20,30,none")]
    delta_max: String,
    /// Seeds: "1-6", "1,3,5" or "1-3,7".
    #[arg(long, default_value = "1-3")]
    seeds: String,
    /// Study folder.
    #[arg(long, default_value = "reports/paper")]
    out: PathBuf,
    /// Runs at a time (child processes); the threads are divided between them.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Worker threads in all (per task with --task).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Length scale: total steps, reset interval, learning start and box pool times this
    /// (0.1: a quick look; the report says which scale it was made at).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Only gather the finished runs (here or copied from a cluster) into the report.
    #[arg(long)]
    report_only: bool,
    /// Write a Slurm job-array script for the study to this path, and stop.
    #[arg(long)]
    slurm: Option<PathBuf>,
    /// Run one task of the study in --out (what the child processes and Slurm tasks run).
    #[arg(long)]
    task: Option<String>,
    /// Skip the static-yaw reference search.
    #[arg(long)]
    no_static: bool,
    /// With --report-only: also run the static-yaw search if it is not cached (it needs no
    /// training runs; the full study runs it after the last run).
    #[arg(long)]
    with_static: bool,
    /// Ablation table instead of a study: finished run folders (or study folders, for all
    /// their runs), comma-separated; writes <out>/ablation.md and <out>/ablation.csv.
    #[arg(long)]
    ablation: Option<String>,
}

/// Draw a run's training curves (metrics.csv -> training.png).
#[derive(clap::Args)]
struct PlotArgs {
    /// Run folder (default: the latest in runs/).
    #[arg(long)]
    run: Option<PathBuf>,
}

/// Training throughput with updates for a config (paper: 3 agents x 15 envs) and the
/// projected wall time of its full run.
#[derive(clap::Args)]
struct BenchArgs {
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

/// Write a policy blob for the runtime.
#[derive(clap::Args)]
struct ExportArgs {
    /// Seeded random actors of the paper's size (6-256-256-1) instead of a trained run.
    #[arg(long)]
    synthetic: bool,
    /// Run folder to export (default: the latest in runs/).
    #[arg(long)]
    run: Option<PathBuf>,
    /// Seed of the synthetic weights.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output file.
    #[arg(long, default_value = "policy.bin")]
    out: PathBuf,
    /// Only this turbine's actor (what one turbine controller needs; the header still
    /// records the farm size). Default: every actor.
    #[arg(long)]
    turbine: Option<u8>,
}

/// Validate a policy blob and print its summary (non-zero exit if it is rejected).
#[derive(clap::Args)]
struct InspectArgs {
    /// The blob.
    file: PathBuf,
}

/// Write a synthetic SCADA trace (with NaN, spikes and 359->1 deg wraps).
#[derive(clap::Args)]
struct ScadaTraceArgs {
    /// Seed.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Samples (control intervals).
    #[arg(long, default_value_t = 2400)]
    samples: usize,
    /// Turbines (yaw columns).
    #[arg(long, default_value_t = 3)]
    turbines: usize,
    /// Output file.
    #[arg(long, default_value = "trace.bin")]
    out: PathBuf,
}

#[derive(Subcommand)]
enum SurrogateCommand {
    /// Fit the three-layer network on `sim loads-dataset` output and export it.
    Fit(FitArgs),
}

/// Which inputs `trainer surrogate fit` feeds the network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum SurrogateInputs {
    /// The paper's nine: sector wind speeds and TIs, yaw offset.
    Paper,
    /// The paper's nine and the farm's ambient wind speed and TI.
    Ambient,
}

/// `trainer surrogate fit`.
#[derive(clap::Args)]
struct FitArgs {
    /// Load cases CSV.
    #[arg(long, default_value = "loads.csv")]
    data: PathBuf,
    /// Output blob.
    #[arg(long, default_value = "del_surrogate.bin")]
    out: PathBuf,
    /// Held-out cases with predictions (CSV).
    #[arg(long)]
    holdout_out: Option<PathBuf>,
    /// Adam epochs (full batch).
    #[arg(long, default_value_t = 3000)]
    epochs: usize,
    /// Hidden width of the two hidden layers (64: about 1.2 us per turbine in the loop).
    #[arg(long, default_value_t = 64)]
    hidden: i64,
    /// Adam learning rate.
    #[arg(long, default_value_t = 2e-3)]
    lr: f64,
    /// Minimise the relative instead of the absolute squared error.
    #[arg(long)]
    relative_loss: bool,
    /// Adam weight decay.
    #[arg(long, default_value_t = 0.0)]
    weight_decay: f64,
    /// Loss weight of the paper-layout rows (1: like every other row).
    #[arg(long, default_value_t = 4.0)]
    paper_weight: f64,
    /// Inputs: `ambient` (the paper's 9 and the farm's ambient wind speed and TI, 11: the
    /// shipped file) or `paper` (the paper's 9); docs/loads.md compares them.
    #[arg(long, value_enum, default_value_t = SurrogateInputs::Ambient)]
    inputs: SurrogateInputs,
    /// Also feed the spreads of the left-right and top-bottom sector differences (13
    /// inputs, after the ambient ones; docs/loads.md compares them).
    #[arg(long)]
    sector_asymmetry: bool,
    /// Networks in the ensemble (their mean is the estimate; each costs about 0.8 us per
    /// turbine in the loop).
    #[arg(long, default_value_t = 1)]
    ensemble: usize,
    /// Rows recorded by `sim surrogate-check --rows-out`: also report the new network's
    /// Delta agreement where the reward uses it (no simulation).
    #[arg(long)]
    check_rows: Option<PathBuf>,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

impl TrainArgs {
    fn run(self) -> anyhow::Result<()> {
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

impl ReproduceArgs {
    fn run(self) -> anyhow::Result<()> {
        let ReproduceArgs {
            config,
            delta_max,
            seeds,
            out,
            jobs,
            threads,
            scale,
            report_only,
            slurm,
            task,
            no_static,
            with_static,
            ablation,
        } = self;
        use wakesteer_trainer::reproduce;
        if let Some(list) = ablation {
            let dirs: Vec<PathBuf> = list
                .split(',')
                .map(str::trim)
                .filter(|d| !d.is_empty())
                .map(PathBuf::from)
                .collect();
            let p = reproduce::write_ablation(&dirs, &out)?;
            println!(
                "wrote {} and {}",
                p.display(),
                out.join("ablation.csv").display()
            );
            return Ok(());
        }
        if let Some(name) = task {
            let o = reproduce::run_task(&out, &name, threads, None)?;
            println!("{name}: {o:?}");
            return Ok(());
        }
        if !report_only {
            let mut study = reproduce::Study::new(
                &config,
                reproduce::parse_delta_max_list(&delta_max)?,
                reproduce::parse_seeds(&seeds)?,
                scale,
            )?;
            if no_static {
                study.static_coarse_deg = 0.0;
            }
            study.save_or_check(&out)?;
        }
        let exe = std::env::current_exe()?;
        if let Some(path) = slurm {
            let text = reproduce::slurm_script(&out, &exe.display().to_string(), jobs.max(1))?;
            std::fs::write(&path, text).with_context(|| path.display().to_string())?;
            println!("wrote {}; submit it with sbatch, then run `trainer reproduce --out {} --report-only`", path.display(), out.display());
            return Ok(());
        }
        if !report_only {
            let t0 = std::time::Instant::now();
            let (ran, skipped) = reproduce::run_all(&out, &exe, jobs, threads)?;
            println!(
                "study {}: {ran} run(s) trained and evaluated, {skipped} already finished ({:.1} min)",
                out.display(),
                t0.elapsed().as_secs_f64() / 60.0
            );
        }
        let pts = reproduce::static_reference(&out, threads, !report_only || with_static)?;
        let report = reproduce::write_report(&out, &pts)?;
        println!("wrote {}", report.display());
        Ok(())
    }
}

impl PlotArgs {
    fn run(self) -> anyhow::Result<()> {
        let PlotArgs { run } = self;
        let run = resolve_run(run)?;
        train::plot_metrics(&run.join("metrics.csv"), &run.join("training.png"))?;
        println!("wrote {}", run.join("training.png").display());
        Ok(())
    }
}

impl BenchArgs {
    fn run(self) -> anyhow::Result<()> {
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

impl EvalArgs {
    fn run(self) -> anyhow::Result<()> {
        let EvalArgs {
            run,
            box_file,
            box_seed,
            duration,
            analysis_from,
        } = self;
        let run = resolve_run(run)?;
        let (cfg, _) = Config::load(&run.join("config.toml"))?;
        let out = run.join(eval::eval_dir_name(box_file.as_deref(), box_seed));
        let (turb, seed_used) = match box_file {
            Some(p) => (wakesteer_sim::TurbulenceBox::open(&p, true)?.shared(), None),
            None => {
                eval::check_unseen_box(&cfg, box_seed)?;
                (train::pool_box(&cfg, box_seed)?, Some(box_seed))
            }
        };
        let s = eval::evaluate(
            &cfg,
            &run.join("policy.bin"),
            turb,
            duration,
            analysis_from,
            &out,
        )?;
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

impl ExportArgs {
    fn run(self) -> anyhow::Result<()> {
        let ExportArgs {
            synthetic: is_synthetic,
            run,
            seed,
            out,
            turbine,
        } = self;
        let (full, from) = if is_synthetic {
            let spec = synthetic::paper_synthetic_policy(seed);
            (build_blob(&spec)?, None)
        } else {
            let run = resolve_run(run)?;
            let bytes = AlignedBytes::read(run.join("policy.bin"))
                .with_context(|| run.display().to_string())?;
            Policy::from_bytes(bytes.as_bytes()).with_context(|| run.display().to_string())?;
            (bytes.as_bytes().to_vec(), Some(run))
        };
        let blob = match turbine {
            None => full,
            Some(t) => {
                let aligned = AlignedBytes::new(&full);
                let policy = Policy::from_bytes(aligned.as_bytes())?;
                wakesteer_export::single_turbine_blob(&policy, t)?
            }
        };
        std::fs::write(&out, &blob).with_context(|| format!("cannot write {}", out.display()))?;
        let aligned = AlignedBytes::new(&blob);
        let policy = Policy::from_bytes(aligned.as_bytes())?;
        let from = from.map_or(String::new(), |r| format!(" from {}", r.display()));
        print!(
            "wrote {}{from}\n{}",
            out.display(),
            summary(&policy, blob.len())
        );
        Ok(())
    }
}

impl InspectArgs {
    fn run(self) -> anyhow::Result<()> {
        let InspectArgs { file } = self;
        let bytes =
            AlignedBytes::read(&file).with_context(|| format!("cannot read {}", file.display()))?;
        let policy = Policy::from_bytes(bytes.as_bytes())
            .with_context(|| format!("{}: rejected", file.display()))?;
        print!(
            "{}\n{}",
            file.display(),
            summary(&policy, bytes.as_bytes().len())
        );
        Ok(())
    }
}

impl ScadaTraceArgs {
    fn run(self) -> anyhow::Result<()> {
        let ScadaTraceArgs {
            seed,
            samples,
            turbines,
            out,
        } = self;
        let t = trace::synthetic_trace(seed, samples, turbines);
        std::fs::write(&out, t.to_bytes())
            .with_context(|| format!("cannot write {}", out.display()))?;
        println!(
            "wrote {} ({} samples, {} turbines)",
            out.display(),
            t.len(),
            turbines
        );
        Ok(())
    }
}

impl FitArgs {
    fn run(self) -> anyhow::Result<()> {
        let FitArgs {
            data,
            out,
            holdout_out,
            epochs,
            hidden,
            lr,
            seed,
            check_rows,
            relative_loss,
            weight_decay,
            paper_weight,
            inputs,
            sector_asymmetry,
            ensemble,
        } = self;
        let cfg = surrogate::FitConfig {
            epochs,
            hidden,
            lr,
            seed,
            relative_loss,
            weight_decay,
            paper_weight,
            ambient: inputs == SurrogateInputs::Ambient,
            sector_asymmetry,
            ensemble,
            ..Default::default()
        };
        let r = surrogate::fit(&data, &out, holdout_out.as_deref(), &cfg)?;
        println!(
            "wrote {} ({} x {}-{}-{}-1, {} training / {} held-out rows; held-out boxes {:?})",
            out.display(),
            cfg.ensemble.max(1),
            cfg.n_inputs(),
            cfg.hidden,
            cfg.hidden,
            r.n_train,
            r.n_holdout,
            r.holdout_boxes
        );
        println!(
            "R^2 train {:.3}, held-out {:.3}; held-out mean |error| {:.1} %",
            r.r2_train,
            r.r2_holdout,
            100.0 * r.mare_holdout
        );
        for (g, n, r2, e) in &r.by_group {
            println!(
                "  held-out {g:<14} {n:>5} rows: R^2 {r2:.3}, mean |error| {:.1} %",
                100.0 * e
            );
        }
        if let Some(rows) = check_rows {
            let text =
                std::fs::read_to_string(&rows).with_context(|| rows.display().to_string())?;
            let sur = wakesteer_sim::loads::surrogate::DelSurrogate::open(&out)?;
            let (stats, detail, _) =
                wakesteer_sim::loads::check::agreement_detail_from_rows(&text, &sur)?;
            for ((ws, ti), setting, d_rf, d_su, del_rf, del_su) in detail {
                let dels: Vec<String> = del_rf
                    .iter()
                    .zip(&del_su)
                    .map(|(a, b)| format!("{a:.0}/{b:.0} ({:+.1} %)", 100.0 * (b / a - 1.0)))
                    .collect();
                println!(
                    "  {ws} m/s TI {ti} setting {setting:>2}: Delta rainflow {d_rf:+6.1} surrogate {d_su:+6.1} pp; DEL {}",
                    dels.join("  ")
                );
            }
            for ((ws, ti), s) in stats {
                println!(
                    "  check rows {ws} m/s TI {ti}: Delta |surrogate - rainflow| mean {:.2} pp, worst {:.2} pp; per-turbine DEL worst {:.1} %",
                    s.mean_abs_diff_pp, s.worst_abs_diff_pp, s.worst_del_pct
                );
            }
        }
        Ok(())
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Train(a) => a.run(),
        Command::Reproduce(a) => a.run(),
        Command::Plot(a) => a.run(),
        Command::Bench(a) => a.run(),
        Command::Eval(a) => a.run(),
        Command::Export(a) => a.run(),
        Command::Inspect(a) => a.run(),
        Command::Surrogate {
            command: SurrogateCommand::Fit(a),
        } => a.run(),
        Command::ScadaTrace(a) => a.run(),
        Command::Rollout(a) => a.run(),
    }
}

/// The given run folder, or the most recently modified one under runs/.
fn resolve_run(run: Option<PathBuf>) -> anyhow::Result<PathBuf> {
    if let Some(r) = run {
        return Ok(r);
    }
    let entries =
        std::fs::read_dir("runs").map_err(|_| anyhow!("no --run given and no runs/ folder"))?;
    entries
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("policy.bin").exists())
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())
        .map(|e| e.path())
        .ok_or_else(|| anyhow!("no finished run under runs/"))
}

fn main() -> ExitCode {
    wakesteer_trainer::tune_openmp();
    wakesteer_trainer::portable_kernels();
    wakesteer_trainer::keep_freed_tensors_in_the_heap();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
