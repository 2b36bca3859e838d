//! `trainer reproduce`: the paper's study (plan, runs, static reference, report), one task of
//! it, its Slurm script, or an ablation table.

use anyhow::Context;
use std::path::PathBuf;

/// The paper's study: one run per (Delta_max, seed), each evaluated on the same unseen box,
/// the static-yaw reference, and <out>/report.md. Resumable: finished runs are skipped,
/// killed ones resume from their checkpoint.
#[derive(clap::Args)]
pub struct ReproduceArgs {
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
    /// With --report-only: also run the static-yaw search and evaluate the representatives
    /// on the further unseen boxes where they are not cached (the full study does both
    /// after its last run).
    #[arg(long)]
    with_static: bool,
    /// Yaw dead bands (deg, comma-separated; "" for none) each representative is re-exported
    /// with and evaluated on the study's and the further boxes: the report's commissioning
    /// dead band. Computed where the further boxes are.
    #[arg(long, default_value = "2,3,4")]
    deployment_bands: String,
    /// Ablation table instead of a study: finished run folders (or study folders, for all
    /// their runs), comma-separated; writes <out>/ablation.md and <out>/ablation.csv.
    #[arg(long)]
    ablation: Option<String>,
}

impl ReproduceArgs {
    pub fn run(self) -> anyhow::Result<()> {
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
            deployment_bands,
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
        reproduce::deployable_static(&out, threads, !report_only || with_static)?;
        reproduce::attainable_static(&out, &pts, threads, !report_only || with_static)?;
        // The representatives on further unseen boxes (cached in their run folders).
        reproduce::evaluate_representatives(&out, !report_only || with_static)?;
        let bands = reproduce::parse_bands(&deployment_bands)?;
        reproduce::evaluate_bands(&out, &bands, !report_only || with_static)?;
        let report = reproduce::write_report(&out, &pts)?;
        println!("wrote {}", report.display());
        Ok(())
    }
}
