//! The policy blob's commands: `trainer export` (a run's or synthetic actors), `trainer
//! inspect` (validate and summarise) and `trainer scada-trace` (a synthetic trace with faults
//! to replay a blob on the firmware).

use crate::resolve_run;
use anyhow::Context;
use std::path::PathBuf;
use wakesteer_export::{build_blob, summary, synthetic, trace, AlignedBytes, Policy};

/// Write a policy blob for the runtime.
#[derive(clap::Args)]
pub struct ExportArgs {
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
    /// The runtime's yaw dead band to write into the header, deg (a commissioning setting:
    /// the actors are unchanged). Default: the run's (`env.yaw_deadband_deg`).
    #[arg(long)]
    yaw_deadband_deg: Option<f32>,
}

impl ExportArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let ExportArgs {
            synthetic: is_synthetic,
            run,
            seed,
            out,
            turbine,
            yaw_deadband_deg,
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
        // Each edit reads the blob as it stands and writes it again (validated on the way).
        let mut blob = full;
        if let Some(t) = turbine {
            blob = edited(&blob, |p| wakesteer_export::single_turbine_blob(p, t))
                .with_context(|| format!("--turbine {t}"))?;
        }
        if let Some(deg) = yaw_deadband_deg {
            blob = edited(&blob, |p| wakesteer_export::with_yaw_deadband(p, deg))
                .with_context(|| format!("--yaw-deadband-deg {deg}"))?;
        }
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

/// `blob` parsed (aligned) and handed to `edit`, which writes the edited blob.
fn edited(
    blob: &[u8],
    edit: impl FnOnce(&Policy<'_>) -> Result<Vec<u8>, wakesteer_export::ExportError>,
) -> anyhow::Result<Vec<u8>> {
    let aligned = AlignedBytes::new(blob);
    let policy = Policy::from_bytes(aligned.as_bytes())?;
    Ok(edit(&policy)?)
}

/// Validate a policy blob and print its summary (non-zero exit if it is rejected).
#[derive(clap::Args)]
pub struct InspectArgs {
    /// The blob.
    file: PathBuf,
}

impl InspectArgs {
    pub fn run(self) -> anyhow::Result<()> {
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

/// Write a synthetic SCADA trace (with NaN, spikes and 359->1 deg wraps).
#[derive(clap::Args)]
pub struct ScadaTraceArgs {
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

impl ScadaTraceArgs {
    pub fn run(self) -> anyhow::Result<()> {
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
