//! `trainer`: wakesteer's command line for policies.
//!
//! Subcommands: `train`, `eval` (through the runtime), `reproduce` (the paper's study),
//! `plot`, `bench`, `export` (a trained run or synthetic actors), `inspect` (validate a blob
//! with the runtime's parser and summarise it), `scada-trace` (a synthetic SCADA trace with
//! faults, for replaying a policy on the firmware), `rollout` (the Python package's
//! reference) and `surrogate fit` (the DEL surrogate, tch). Each subcommand is an `Args`
//! struct with a `run()` in its own module; the work is in the libraries
//! (`wakesteer_trainer`, `wakesteer_env`, `wakesteer_export`).

// The doc comments of the Args structs are clap's `--help` text, which prints them as
// written: placeholders such as <out> must stay bare there, so rustdoc's HTML-tag check is
// off here.
#![allow(rustdoc::invalid_html_tags)]

mod bench;
mod blob;
mod eval;
mod reproduce;
mod rollout;
mod surrogate;
mod train;

use anyhow::anyhow;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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
    Train(train::TrainArgs),
    /// Evaluate a trained run through the runtime against the greedy baseline on an unseen box.
    Eval(eval::EvalArgs),
    /// The paper's study: one run per (Delta_max, seed), each evaluated on the same unseen box,
    /// the static-yaw reference, and <out>/report.md. Resumable: finished runs are skipped,
    /// killed ones resume from their checkpoint.
    Reproduce(reproduce::ReproduceArgs),
    /// Draw a run's training curves (metrics.csv -> training.png).
    Plot(train::PlotArgs),
    /// Training throughput with updates for a config (paper: 3 agents x 15 envs) and the
    /// projected wall time of its full run.
    Bench(bench::BenchArgs),
    /// Write a policy blob for the runtime.
    Export(blob::ExportArgs),
    /// Validate a policy blob and print its summary (non-zero exit if it is rejected).
    Inspect(blob::InspectArgs),
    /// The sector-averaged DEL surrogate.
    Surrogate {
        #[command(subcommand)]
        command: surrogate::SurrogateCommand,
    },
    /// Write a synthetic SCADA trace (with NaN, spikes and 359->1 deg wraps).
    ScadaTrace(blob::ScadaTraceArgs),
    /// Step one episode with given actions and write the observations and rewards as bits
    /// (the reference the Python package is checked against).
    Rollout(rollout::RolloutArgs),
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
            command: surrogate::SurrogateCommand::Fit(a),
        } => a.run(),
        Command::ScadaTrace(a) => a.run(),
        Command::Rollout(a) => a.run(),
    }
}

/// The given run folder, or the most recently modified one under runs/.
pub fn resolve_run(run: Option<PathBuf>) -> anyhow::Result<PathBuf> {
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
