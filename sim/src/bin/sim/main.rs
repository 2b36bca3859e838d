//! `sim`: run a farm with given yaw offsets, build a pool of turbulence boxes, make and check
//! the DEL surrogate's data, export boxes, or benchmark. Each subcommand is an `Args` struct
//! with a `run()` in its own module; the work is in the library (`wakesteer_sim`). The
//! flags are this binary's alone: the library has no clap.

// The doc comments of the Args structs are clap's `--help` text, which prints them as
// written: placeholders such as <out> must stay bare there, so rustdoc's HTML-tag check is
// off here.
#![allow(rustdoc::invalid_html_tags)]

mod bench;
mod boxes;
mod hawc2;
mod inflow;
mod loads;
mod run;
mod surrogate_check;
mod wake;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sim",
    version,
    about = "wakesteer's Dynamic Wake Meandering farm simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the farm and write one CSV row per step.
    Run(run::RunArgs),
    /// Generate (or reuse) a pool of Mann boxes.
    Boxes(boxes::BoxesArgs),
    /// Generate surrogate training data from farm simulations: one row per turbine per
    /// 10-minute window (sector inputs, window-mean yaw, rainflow DEL).
    LoadsDataset(loads::LoadsDatasetArgs),
    /// Simulate load cases and print one CSV row each (sector inputs and rainflow DEL).
    LoadsCase(loads::LoadsCaseArgs),
    /// Check the DEL surrogate where the reward uses it: the paper's case on held-out boxes,
    /// yaw settings of the first two turbines against the greedy baseline, run-mean
    /// max-to-max Delta from the surrogate vs 10-minute sliding-window rainflow DEL.
    SurrogateCheck(surrogate_check::SurrogateCheckArgs),
    /// Write a box (given or generated from --ws/--ti/--seed) as HAWC2 binary files u.bin, v.bin, w.bin.
    Hawc2Export(hawc2::Hawc2ExportArgs),
    /// Benchmark: simulated seconds per CPU-second (one farm; agents' + baseline farm) and box generation.
    Bench(bench::BenchArgs),
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => a.run(),
        Command::Boxes(a) => a.run(),
        Command::LoadsDataset(a) => a.run(),
        Command::LoadsCase(a) => a.run(),
        Command::SurrogateCheck(a) => a.run(),
        Command::Hawc2Export(a) => a.run(),
        Command::Bench(a) => a.run(),
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
