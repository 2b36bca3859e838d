//! Running a study: one task per run (train, resuming from a checkpoint, then evaluate),
//! the orchestrator that runs the unfinished tasks as child processes, the study lock, and
//! the static-yaw reference on the evaluation box.

use super::plan::{read_toml, write_toml, RunSpec, Study};
use crate::error::{Error, IoAt, Result};
use crate::static_yaw::{self, StaticPoint};
use crate::{eval, train};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `runs/<name>/trained.toml`: written once training has finished.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trained {
    /// Wall time of the training calls, summed over attempts, s.
    pub wall_s: f64,
    /// Environment steps.
    pub steps: usize,
    /// Attempts (1 = never interrupted).
    pub attempts: usize,
}

/// What [`run_task`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskOutcome {
    /// Trained (or resumed) and evaluated now.
    Done,
    /// Everything was there already.
    Skipped,
    /// Stopped at `max_steps` before the end (a simulated kill, or a time-boxed session).
    Interrupted,
}

/// True when the run has trained and been evaluated.
pub fn run_finished(study: &Study, out: &Path, run: &RunSpec) -> bool {
    let dir = out.join("runs").join(&run.name);
    dir.join("trained.toml").exists() && study.eval_dir(&dir).join("summary.toml").exists()
}

/// Train (resuming from a checkpoint if there is one) and evaluate one run of the study in
/// `out`. `max_steps` stops training early, leaving the checkpoint as a kill would.
pub fn run_task(
    out: &Path,
    name: &str,
    threads: usize,
    max_steps: Option<usize>,
) -> Result<TaskOutcome> {
    let study = Study::load(out)?;
    let run = study.run_named(name)?;
    let dir = out.join("runs").join(&run.name);
    if run_finished(&study, out, &run) {
        return Ok(TaskOutcome::Skipped);
    }
    let cfg = study.run_config(&run, threads)?;
    std::fs::create_dir_all(&dir).at(&dir)?;
    let trained_path = dir.join("trained.toml");
    if !trained_path.exists() {
        let attempts_path = dir.join("attempts.toml");
        let mut so_far: Trained = read_toml(&attempts_path).unwrap_or(Trained {
            wall_s: 0.0,
            steps: cfg.train.total_steps,
            attempts: 0,
        });
        so_far.attempts += 1;
        let text = toml::to_string(&cfg)?;
        let text = format!(
            "# trainer reproduce: run {} of {}\n{text}",
            run.name, study.config_path
        );
        let resume = dir.join("checkpoint/state.toml").exists();
        let steps = max_steps.map_or(cfg.train.total_steps, |m| m.min(cfg.train.total_steps));
        let t0 = std::time::Instant::now();
        train::train_steps(&cfg, &text, &dir, steps, resume)?;
        so_far.wall_s += t0.elapsed().as_secs_f64();
        write_toml(&attempts_path, &so_far)?;
        if steps < cfg.train.total_steps {
            return Ok(TaskOutcome::Interrupted);
        }
        write_toml(&trained_path, &so_far)?;
    }
    let turb = train::pool_box(&cfg, study.eval_box_seed)?;
    let ed = study.eval_dir(&dir);
    let s = eval::evaluate(
        &cfg,
        &dir.join("policy.bin"),
        turb,
        study.duration_s,
        study.analysis_from_s,
        &ed,
    )?;
    let md = s.markdown(
        Path::new(&run.name),
        Some(study.eval_box_seed),
        study.duration_s,
        study.analysis_from_s,
        &cfg,
    );
    std::fs::write(ed.join("summary.md"), md).at(&ed.join("summary.md"))?;
    Ok(TaskOutcome::Done)
}

/// Generate (or find cached) every box the study's runs and its evaluation use, on
/// `threads` threads, before any run starts: runs then only read them.
pub fn prepare_boxes(study: &Study, threads: usize) -> Result<()> {
    let runs = study.runs();
    let cfg = study.run_config(&runs[0], 1)?;
    let mut seeds: Vec<u64> = (0..cfg.env.box_pool as u64)
        .map(|k| cfg.env.box_seed + k)
        .collect();
    seeds.push(study.eval_box_seed);
    let pb = wakesteer_plot::progress::bar(seeds.len() as u64, "boxes");
    let done = wakesteer_sim::parallel::map_in_order(&seeds, threads, |&s| {
        let r = train::pool_box(&cfg, s).map(|_| ());
        pb.inc(1);
        r
    });
    pb.finish_and_clear();
    Ok(done.into_iter().collect::<wakesteer_env::Result<()>>()?)
}

/// `<out>/study.lock`: one orchestrator per study folder at a time (a second one would start
/// the same runs twice). Holds the owner's host and pid; a lock whose process is gone (a
/// killed study) is taken over. Removed on drop.
pub struct StudyLock {
    path: PathBuf,
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

impl StudyLock {
    /// Take the lock, or say who holds it.
    pub fn take(out: &Path) -> Result<Self> {
        let path = out.join("study.lock");
        if let Ok(text) = std::fs::read_to_string(&path) {
            let mut it = text.split_whitespace();
            let (host, pid) = (it.next().unwrap_or(""), it.next().unwrap_or(""));
            let alive = !pid.is_empty() && Path::new(&format!("/proc/{pid}")).exists();
            if host == host_name() && alive && pid != std::process::id().to_string() {
                return Err(Error::Study(format!(
                    "{} is being run by process {pid} on this machine; wait for it or stop it \
                     (a killed study leaves a stale lock, which is taken over)",
                    out.display()
                )));
            }
        }
        std::fs::write(&path, format!("{} {}\n", host_name(), std::process::id())).at(&path)?;
        Ok(StudyLock { path })
    }
}

impl Drop for StudyLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Run every unfinished task of the study in `out`, `jobs` child processes of `exe` at a
/// time (`exe reproduce --out <out> --task <name> --threads <t>`, log in
/// `runs/<name>/task.log`). Returns (tasks run, tasks skipped).
pub fn run_all(out: &Path, exe: &Path, jobs: usize, threads: usize) -> Result<(usize, usize)> {
    let study = Study::load(out)?;
    let _lock = StudyLock::take(out)?;
    let runs = study.runs();
    let pending: Vec<&RunSpec> = runs
        .iter()
        .filter(|r| !run_finished(&study, out, r))
        .collect();
    let skipped = runs.len() - pending.len();
    if !pending.is_empty() {
        prepare_boxes(&study, threads)?;
        // Warm-start searches, once per Delta_max, before two runs could start the same one.
        let cfgs = pending
            .iter()
            .map(|r| study.run_config(r, 1))
            .collect::<Result<Vec<_>>>()?;
        crate::warm_start::prepare(&cfgs, threads)?;
    }
    let per_task = (threads / jobs.max(1)).max(1);
    let pb = wakesteer_plot::progress::bar(pending.len() as u64, "study runs");
    let mut queue = pending.iter();
    let mut running: Vec<(String, std::process::Child)> = Vec::new();
    let mut failed: Vec<String> = Vec::new();
    loop {
        while running.len() < jobs.max(1) {
            let Some(r) = queue.next() else { break };
            let dir = out.join("runs").join(&r.name);
            std::fs::create_dir_all(&dir).at(&dir)?;
            let log_path = dir.join("task.log");
            let log = std::fs::File::create(&log_path).at(&log_path)?;
            let child = std::process::Command::new(exe)
                .args(["reproduce", "--out"])
                .arg(out)
                .args(["--task", &r.name, "--threads", &per_task.to_string()])
                .stdout(log.try_clone().at(&log_path)?)
                .stderr(log)
                .spawn()
                .at(exe)?;
            running.push((r.name.clone(), child));
        }
        if running.is_empty() {
            break;
        }
        pb.set_message(
            running
                .iter()
                .map(|r| r.0.as_str())
                .collect::<Vec<_>>()
                .join(" "),
        );
        std::thread::sleep(std::time::Duration::from_millis(200));
        let mut k = 0;
        while k < running.len() {
            match running[k].1.try_wait().at(exe)? {
                Some(status) => {
                    let (name, _) = running.remove(k);
                    if !status.success() {
                        failed.push(name);
                    }
                    pb.inc(1);
                }
                None => k += 1,
            }
        }
    }
    pb.finish_and_clear();
    if !failed.is_empty() {
        return Err(Error::Study(format!(
            "{} run(s) failed: {} (see runs/<name>/task.log; rerun to resume them)",
            failed.len(),
            failed.join(", ")
        )));
    }
    Ok((pending.len(), skipped))
}

/// The static-yaw points cached in a `static_yaw.csv` (none if the file is missing or
/// holds none).
pub fn read_static_csv(path: &Path) -> Vec<StaticPoint> {
    std::fs::read_to_string(path)
        .map(|text| {
            text.lines()
                .skip(1)
                .filter_map(|l| {
                    let v: Vec<f64> = l.split(',').filter_map(|x| x.parse().ok()).collect();
                    (v.len() == 4).then(|| StaticPoint {
                        yaw0_deg: v[0],
                        yaw1_deg: v[1],
                        power_gain: v[2],
                        delta_rainflow_pct: v[3],
                    })
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Static-yaw points as a `static_yaw.csv` (what [`read_static_csv`] reads).
pub fn static_csv(pts: &[StaticPoint]) -> String {
    let mut text = String::from("yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct\n");
    for p in pts {
        let _ = writeln!(
            text,
            "{},{},{:.6},{:.4}",
            p.yaw0_deg, p.yaw1_deg, p.power_gain, p.delta_rainflow_pct
        );
    }
    text
}

/// The static-yaw reference on the evaluation box (cached in `<out>/static_yaw.csv`); with
/// `compute` false only the cached points (none if there are none).
pub fn static_reference(out: &Path, threads: usize, compute: bool) -> Result<Vec<StaticPoint>> {
    let study = Study::load(out)?;
    let path = out.join("static_yaw.csv");
    let pts = read_static_csv(&path);
    if !pts.is_empty() {
        return Ok(pts);
    }
    if study.static_coarse_deg <= 0.0 || !compute {
        return Ok(Vec::new());
    }
    let cfg = study.base()?;
    let turb = train::pool_box(&cfg, study.eval_box_seed)?;
    let env = eval::evaluation_env(&cfg, turb)?;
    let limits: Vec<Option<f64>> = study.delta_max.iter().map(|d| d.pct()).collect();
    let s = study.static_search(threads);
    let pts = static_yaw::search(
        &env,
        cfg.env.yaw_limit_deg,
        cfg.env.control_interval_s,
        &limits,
        &s,
    )?;
    std::fs::write(&path, static_csv(&pts)).at(&path)?;
    Ok(pts)
}
