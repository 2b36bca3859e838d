//! `trainer reproduce`: the paper's study as one resumable command. One training run per
//! (Delta_max, seed) under `<out>/runs/<name>/`, each evaluated through `runtime-nostd` on the
//! same unseen box, the static-yaw upper reference on that box, and `<out>/report.md` with
//! the figures, all regenerated from the run folders by `--report-only`.
//!
//! Layout of `<out>`: `study.toml` (the plan: base config text, Delta_max values, seeds,
//! scale, evaluation protocol), `runs/<name>/` (a `trainer train` folder plus `trained.toml`
//! and `eval-box<seed>/`), `static_yaw.csv`, `static_training_boxes.csv` and
//! `static_deployed.csv` (the deployable reference), `static_attainable.csv` (the static
//! reference under the within-95 % criterion), `report.md`, `runs.csv`, `figures/`, and
//! `policies/<delta>.bin` (the representative blobs).
//!
//! Each run is one child process (`trainer reproduce --out <out> --task <name>`): libtorch's
//! generator is global to a process and every run reseeds it per vector step, so runs in
//! one process could not run side by side and stay reproducible. The same task command is
//! what a Slurm array task runs (`--slurm`). A finished task is skipped; a killed one
//! resumes from its last checkpoint (one episode at most is recomputed, bit for bit).
//!
//! The parts, by job: [`plan`] (the study's plan and run configs), [`orchestrate`] (tasks,
//! child processes, the lock, the static-yaw reference), [`deployable`] (the static
//! setting chosen on training boxes, run on the evaluation box), [`attainable`] (the best
//! static setting within the limit over 95 % of the evaluation box's region), [`results`] (the report as a value,
//! read from the run folders), [`render`] (the report's Markdown and `runs.csv`),
//! [`figures`] (its PNGs), [`findings`] (the paper's findings checked), [`other_boxes`] (the representatives on
//! further unseen boxes), [`deployment_band`] (the representatives with wider yaw dead bands), [`ablation`] (one row per run folder, `--ablation`) and
//! [`slurm`] (the job-array script).

pub mod ablation;
pub mod attainable;
pub mod deployable;
pub mod deployment_band;
pub mod figures;
pub mod findings;
pub mod orchestrate;
pub mod other_boxes;
pub mod plan;
pub mod render;
pub mod results;
pub mod slurm;

pub use crate::eval::{TurbineActivity, YawActivity, YawSummary};
pub use ablation::{ablation_rows, write_ablation, AblationRow};
pub use attainable::{attainable_static, Attainable};
pub use deployable::{deployable_static, Deployed};
pub use deployment_band::{evaluate_bands, parse_bands, DEFAULT_BANDS_DEG};
pub use orchestrate::{
    prepare_boxes, run_all, run_finished, run_task, static_reference, StudyLock, TaskOutcome,
    Trained,
};
pub use other_boxes::evaluate_representatives;
pub use plan::{delta_label, parse_delta_max_list, parse_seed_list, parse_seeds, RunSpec, Study};
pub use render::write_report;
pub use results::{gather, representative, LambdaTrace, Report, RunResult};
pub use slurm::slurm_script;
