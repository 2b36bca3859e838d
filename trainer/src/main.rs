//! `trainer`: wakesteer's command line for policies.
//!
//! Subcommands now: `export` (synthetic actors; trained runs come with the trainer issue),
//! `inspect` (validate a blob with the runtime's parser and summarise it), `scada-trace`
//! (a synthetic SCADA trace with faults, for replaying a policy on the firmware), and
//! `surrogate fit` (the DEL surrogate, tch).

use wakesteer_trainer::surrogate;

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
    /// Write a policy blob for the runtime.
    Export {
        /// Seeded random actors of the paper's size (6-256-256-1) instead of a trained run.
        #[arg(long)]
        synthetic: bool,
        /// Seed of the synthetic weights.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output file.
        #[arg(long, default_value = "policy.bin")]
        out: PathBuf,
    },
    /// Validate a policy blob and print its summary (non-zero exit if it is rejected).
    Inspect {
        /// The blob.
        file: PathBuf,
    },
    /// The sector-averaged DEL surrogate.
    Surrogate {
        #[command(subcommand)]
        command: SurrogateCommand,
    },
    /// Write a synthetic SCADA trace (with NaN, spikes and 359->1 deg wraps).
    ScadaTrace {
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
    },
}

#[derive(Subcommand)]
enum SurrogateCommand {
    /// Fit the three-layer network on `sim loads-dataset` output and export it.
    Fit {
        /// Load cases CSV.
        #[arg(long, default_value = "loads.csv")]
        data: PathBuf,
        /// Output blob.
        #[arg(long, default_value = "del_surrogate.bin")]
        out: PathBuf,
        /// Held-out cases with predictions (CSV).
        #[arg(long)]
        holdout_out: Option<PathBuf>,
        /// Adam epochs (full batch; 400 stops before the net over-fits 192 cases).
        #[arg(long, default_value_t = 400)]
        epochs: usize,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Export {
            synthetic: is_synthetic,
            seed,
            out,
        } => {
            if !is_synthetic {
                return Err("no trained run to export yet: pass --synthetic (training arrives with the trainer issue)".into());
            }
            let spec = synthetic::paper_synthetic_policy(seed);
            let blob = build_blob(&spec).map_err(|e| e.to_string())?;
            std::fs::write(&out, &blob)
                .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
            let aligned = AlignedBytes::new(&blob);
            let policy = Policy::from_bytes(aligned.as_bytes()).map_err(|e| e.to_string())?;
            print!("wrote {}\n{}", out.display(), summary(&policy, blob.len()));
            Ok(())
        }
        Command::Inspect { file } => {
            let bytes = AlignedBytes::read(&file)
                .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
            let policy = Policy::from_bytes(bytes.as_bytes())
                .map_err(|e| format!("{}: rejected: {e}", file.display()))?;
            print!(
                "{}\n{}",
                file.display(),
                summary(&policy, bytes.as_bytes().len())
            );
            Ok(())
        }
        Command::Surrogate {
            command:
                SurrogateCommand::Fit {
                    data,
                    out,
                    holdout_out,
                    epochs,
                    seed,
                },
        } => {
            let cfg = surrogate::FitConfig {
                epochs,
                seed,
                ..Default::default()
            };
            let r = surrogate::fit(&data, &out, holdout_out.as_deref(), &cfg)?;
            println!(
                "wrote {} (9-{}-{}-1, {} training / {} held-out cases)",
                out.display(),
                cfg.hidden,
                cfg.hidden,
                r.n_train,
                r.n_holdout
            );
            println!(
                "R^2 train {:.3}, held-out {:.3}; held-out mean |error| {:.1} %",
                r.r2_train,
                r.r2_holdout,
                100.0 * r.mare_holdout
            );
            for (g, n, r2, e) in &r.by_group {
                println!(
                    "  held-out {g:<6} {n:>3} cases: R^2 {r2:.3}, mean |error| {:.1} %",
                    100.0 * e
                );
            }
            Ok(())
        }
        Command::ScadaTrace {
            seed,
            samples,
            turbines,
            out,
        } => {
            let t = trace::synthetic_trace(seed, samples, turbines);
            std::fs::write(&out, t.to_bytes())
                .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
            println!(
                "wrote {} ({} samples, {} turbines)",
                out.display(),
                t.len(),
                turbines
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
