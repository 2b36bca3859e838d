//! `trainer reproduce`: the paper's study as one resumable command. One training run per
//! (Delta_max, seed) under `<out>/runs/<name>/`, each evaluated through `runtime-nostd` on the
//! same unseen box, the static-yaw upper reference on that box, and `<out>/report.md` with
//! the figures, all regenerated from the run folders by `--report-only`.
//!
//! Layout of `<out>`: `study.toml` (the plan: base config text, Delta_max values, seeds,
//! scale, evaluation protocol), `runs/<name>/` (a `trainer train` folder plus `trained.toml`
//! and `eval-box<seed>/`), `static_yaw.csv`, `report.md`, `runs.csv`, `figures/`, and
//! `policies/<delta>.bin` (the representative blobs).
//!
//! Each run is one child process (`trainer reproduce --out <out> --task <name>`): libtorch's
//! generator is global to a process and every run reseeds it per vector step, so runs in
//! one process could not run side by side and stay reproducible. The same task command is
//! what a Slurm array task runs (`--slurm`). A finished task is skipped; a killed one
//! resumes from its last checkpoint (one episode at most is recomputed, bit for bit).

use crate::config::{Config, DeltaMax};
use crate::error::{malformed, toml_at, Error, IoAt, Result};
use crate::static_yaw::{self, StaticPoint, StaticSearch};
use crate::{eval, train};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use wakesteer_sim::plot::{line_panels_png, scatter_png, LinePanel, NamedLine, ScatterPanel};

/// The plan of a study, stored as `<out>/study.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Where the base config came from (for the report).
    pub config_path: String,
    /// The base config's text (the runs override Delta_max, seed and the scaled lengths).
    pub base_config: String,
    /// Delta_max values, pp or "none".
    pub delta_max: Vec<DeltaMax>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Length scale: total steps, reset interval, learning start and box pool are
    /// multiplied by it (1 = the paper's study).
    pub scale: f64,
    /// Seed of the evaluation box (outside every training pool).
    pub eval_box_seed: u64,
    /// Evaluation: simulated time after the developed-flow spin-up, s.
    pub duration_s: f64,
    /// Evaluation: start of the analysis region, s.
    pub analysis_from_s: f64,
    /// Static-yaw search: coarse grid step, deg (0 skips the reference).
    pub static_coarse_deg: f64,
    /// Static-yaw search: refinement step, deg.
    pub static_fine_deg: f64,
}

/// One run of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Folder name under `runs/`, e.g. `dmax-20_seed-1`.
    pub name: String,
    /// Its Delta_max.
    pub delta_max: DeltaMax,
    /// Its seed.
    pub seed: u64,
}

/// A Delta_max as a short label: "20" or "none".
pub fn delta_label(d: &DeltaMax) -> String {
    d.pct().map_or("none".into(), |p| format!("{p}"))
}

/// Parse "1-6", "1,3,5" or "1-3,7" into seeds.
pub fn parse_seeds(s: &str) -> Result<Vec<u64>> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || {
            Error::Usage(format!(
                "--seeds: '{part}' is not a seed or a range like 1-6"
            ))
        };
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (u64, u64) = (
                    a.trim().parse().map_err(|_| bad())?,
                    b.trim().parse().map_err(|_| bad())?,
                );
                if b < a {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().map_err(|_| bad())?),
        }
    }
    if out.is_empty() {
        return Err(Error::Usage("--seeds: no seed given".into()));
    }
    Ok(out)
}

/// Parse "10,20,30,none".
pub fn parse_delta_max_list(s: &str) -> Result<Vec<DeltaMax>> {
    let v: Vec<DeltaMax> = s
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(DeltaMax::parse)
        .collect::<Result<_, _>>()?;
    if v.is_empty() {
        return Err(Error::Usage("--delta-max: no value given".into()));
    }
    Ok(v)
}

impl Study {
    /// A study of the config at `config_path` (read now; the plan keeps its text).
    pub fn new(
        config_path: &Path,
        delta_max: Vec<DeltaMax>,
        seeds: Vec<u64>,
        scale: f64,
    ) -> Result<Self> {
        let (cfg, text) = Config::load(config_path)?;
        if !(scale > 0.0 && scale <= 1.0) {
            return Err(Error::Usage(format!("--scale {scale}: must be in (0, 1]")));
        }
        let s = Study {
            config_path: config_path.display().to_string(),
            base_config: text,
            delta_max,
            seeds,
            scale,
            eval_box_seed: 1000,
            duration_s: 3000.0,
            analysis_from_s: 1000.0,
            static_coarse_deg: if scale < 0.5 { 10.0 } else { 5.0 },
            static_fine_deg: if scale < 0.5 { 5.0 } else { 1.0 },
        };
        eval::check_unseen_box(&cfg, s.eval_box_seed)?;
        Ok(s)
    }

    /// The base config.
    pub fn base(&self) -> Result<Config> {
        Config::from_toml(&self.base_config)
            .map_err(|e| e.in_config_source(Path::new("study.toml base_config")))
    }

    /// Every run, seed-major (a study stopped part-way has every Delta_max for its first
    /// seeds).
    pub fn runs(&self) -> Vec<RunSpec> {
        self.seeds
            .iter()
            .flat_map(|&seed| {
                self.delta_max.iter().map(move |d| RunSpec {
                    name: format!("dmax-{}_seed-{seed}", delta_label(d)),
                    delta_max: *d,
                    seed,
                })
            })
            .collect()
    }

    /// The run's config: the base with its Delta_max and seed, lengths scaled, and `threads`
    /// worker threads (a speed setting only).
    pub fn run_config(&self, run: &RunSpec, threads: usize) -> Result<Config> {
        let mut c = self.base()?;
        c.env.delta_max = run.delta_max;
        c.train.seed = run.seed;
        c.train.threads = threads.max(1);
        if self.scale < 1.0 {
            let f = self.scale;
            let sc = |x: usize| ((x as f64 * f).round() as usize).max(1);
            c.train.total_steps = sc(c.train.total_steps).max(c.env.n_env);
            c.env.reset_interval = sc(c.env.reset_interval);
            c.sac.learning_starts = sc(c.sac.learning_starts).max(c.sac.batch_size);
            c.env.box_pool = sc(c.env.box_pool).max(2);
        }
        c.validate()?;
        Ok(c)
    }

    /// Read `<out>/study.toml`.
    pub fn load(out: &Path) -> Result<Self> {
        let p = out.join("study.toml");
        let text = std::fs::read_to_string(&p).at(&p)?;
        toml::from_str(&text).map_err(toml_at(&p))
    }

    /// Write `<out>/study.toml`, or check that an existing plan there is this one (a study
    /// folder holds one study: resuming with other settings would mix two).
    pub fn save_or_check(&self, out: &Path) -> Result<()> {
        std::fs::create_dir_all(out).at(out)?;
        let p = out.join("study.toml");
        if p.exists() {
            let old = Self::load(out)?;
            if !old.same_plan(self)? {
                return Err(Error::Study(format!(
                    "{} holds a different study (config, Delta_max, seeds or scale differ); \
                     use another --out or delete it",
                    p.display()
                )));
            }
            return Ok(());
        }
        let text = toml::to_string(self)?;
        std::fs::write(&p, text).at(&p)
    }

    /// The same study: the same parsed base config (comments, key order and keys spelled
    /// at their defaults do not matter) and the same runs, scale and protocol.
    pub fn same_plan(&self, other: &Study) -> Result<bool> {
        let strip = |s: &Study| Study {
            config_path: String::new(),
            base_config: String::new(),
            ..s.clone()
        };
        Ok(self.base()? == other.base()? && strip(self) == strip(other))
    }

    /// The run with this folder name.
    pub fn run_named(&self, name: &str) -> Result<RunSpec> {
        self.runs()
            .into_iter()
            .find(|r| r.name == name)
            .ok_or_else(|| Error::Study(format!("no run named {name} in this study")))
    }

    fn eval_dir(&self, run_dir: &Path) -> PathBuf {
        run_dir.join(format!("eval-box{}", self.eval_box_seed))
    }
}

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

fn read_toml<T: for<'de> Deserialize<'de>>(p: &Path) -> Result<T> {
    let text = std::fs::read_to_string(p).at(p)?;
    toml::from_str(&text).map_err(toml_at(p))
}

fn write_toml<T: Serialize>(p: &Path, v: &T) -> Result<()> {
    let text = toml::to_string(v)?;
    // Write then rename, so a kill never leaves a half-written marker.
    let tmp = p.with_extension("toml.tmp");
    std::fs::write(&tmp, text).at(&tmp)?;
    std::fs::rename(&tmp, p).at(p)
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
    let pb = wakesteer_sim::progress::bar(seeds.len() as u64, "boxes");
    let done = wakesteer_sim::parallel::map_in_order(&seeds, threads, |&s| {
        let r = train::pool_box(&cfg, s).map(|_| ());
        pb.inc(1);
        r
    });
    pb.finish_and_clear();
    done.into_iter().collect()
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
    }
    let per_task = (threads / jobs.max(1)).max(1);
    let pb = wakesteer_sim::progress::bar(pending.len() as u64, "study runs");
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
                .at(&exe)?;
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

/// The static-yaw reference on the evaluation box (cached in `<out>/static_yaw.csv`); with
/// `compute` false only the cached points (none if there are none).
pub fn static_reference(out: &Path, threads: usize, compute: bool) -> Result<Vec<StaticPoint>> {
    let study = Study::load(out)?;
    let path = out.join("static_yaw.csv");
    if let Ok(text) = std::fs::read_to_string(&path) {
        let pts: Vec<StaticPoint> = text
            .lines()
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
            .collect();
        if !pts.is_empty() {
            return Ok(pts);
        }
    }
    if study.static_coarse_deg <= 0.0 || !compute {
        return Ok(Vec::new());
    }
    let cfg = study.base()?;
    let turb = train::pool_box(&cfg, study.eval_box_seed)?;
    let env = eval::evaluation_env(&cfg, turb)?;
    let limits: Vec<Option<f64>> = study.delta_max.iter().map(|d| d.pct()).collect();
    let s = StaticSearch {
        coarse_deg: study.static_coarse_deg,
        fine_deg: study.static_fine_deg,
        duration_s: study.duration_s,
        analysis_from_s: study.analysis_from_s,
        threads,
    };
    let pts = static_yaw::search(
        &env,
        cfg.env.yaw_limit_deg,
        cfg.env.control_interval_s,
        &limits,
        &s,
    )?;
    let mut text = String::from("yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct\n");
    for p in &pts {
        let _ = writeln!(
            text,
            "{},{},{:.6},{:.4}",
            p.yaw0_deg, p.yaw1_deg, p.power_gain, p.delta_rainflow_pct
        );
    }
    std::fs::write(&path, text).at(&path)?;
    Ok(pts)
}

/// One finished run's results, as the report uses them.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The run.
    pub spec: RunSpec,
    /// Its evaluation.
    pub eval: eval::EvalSummary,
    /// Training wall time, s.
    pub wall_s: f64,
    /// Mean r_power over the last 10 % of training.
    pub final_r_power: f64,
    /// Yaw activity over the analysis region.
    pub yaw: YawActivity,
}

/// Yaw activity a turbine owner watches: travel and direction reversals per hour, summed over
/// the turbines, over the analysis region.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct YawActivity {
    /// Total yaw travel, deg per hour.
    pub travel_deg_per_h: f64,
    /// Yaw-direction reversals per hour.
    pub reversals_per_h: f64,
}

/// Yaw activity of per-turbine yaw series sampled every `dt_s`.
pub fn yaw_activity(series: &[Vec<f64>], dt_s: f64) -> YawActivity {
    let (mut travel, mut reversals) = (0.0, 0usize);
    let mut hours = 0.0;
    for y in series {
        let mut last_dir = 0i8;
        for w in y.windows(2) {
            let d = w[1] - w[0];
            travel += d.abs();
            let dir = if d > 1e-6 {
                1
            } else if d < -1e-6 {
                -1
            } else {
                0
            };
            if dir != 0 {
                if last_dir != 0 && dir != last_dir {
                    reversals += 1;
                }
                last_dir = dir;
            }
        }
        hours = hours_of(y.len(), dt_s);
    }
    if hours <= 0.0 {
        return YawActivity::default();
    }
    YawActivity {
        travel_deg_per_h: travel / hours,
        reversals_per_h: reversals as f64 / hours,
    }
}

fn hours_of(samples: usize, dt_s: f64) -> f64 {
    samples.saturating_sub(1) as f64 * dt_s / 3600.0
}

/// A CSV file as (header, rows of numbers; non-numbers become NaN).
fn read_numeric_csv(p: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(p).at(p)?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| malformed(p, "empty"))?
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok((header, rows))
}

fn col(header: &[String], name: &str, file: &Path) -> Result<usize> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| malformed(file, format!("no column {name}")))
}

/// The evaluation time series the report draws: (t, agents' farm power, baseline farm power,
/// yaw per turbine), kW and deg.
type EvalSeries = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Vec<f64>>);

fn eval_series(eval_dir: &Path, n: usize) -> Result<EvalSeries> {
    let p = eval_dir.join("timeseries.csv");
    let (h, rows) = read_numeric_csv(&p)?;
    let ct = col(&h, "t_s", &p)?;
    let pa: Vec<usize> = (0..n)
        .map(|i| col(&h, &format!("power_agent_kw_{i}"), &p))
        .collect::<Result<_, _>>()?;
    let pb: Vec<usize> = (0..n)
        .map(|i| col(&h, &format!("power_baseline_kw_{i}"), &p))
        .collect::<Result<_, _>>()?;
    let cy: Vec<usize> = (0..n)
        .map(|i| col(&h, &format!("yaw_deg_{i}"), &p))
        .collect::<Result<_, _>>()?;
    Ok((
        rows.iter().map(|r| r[ct]).collect(),
        rows.iter()
            .map(|r| pa.iter().map(|&c| r[c]).sum())
            .collect(),
        rows.iter()
            .map(|r| pb.iter().map(|&c| r[c]).sum())
            .collect(),
        cy.iter()
            .map(|&c| rows.iter().map(|r| r[c]).collect())
            .collect(),
    ))
}

/// Training curves of one run: (env step, r_power, r_penalty).
fn training_curve(run_dir: &Path) -> Result<Vec<(f64, f64, f64)>> {
    let p = run_dir.join("metrics.csv");
    let (h, rows) = read_numeric_csv(&p)?;
    let (cs, cp, cq) = (
        col(&h, "step", &p)?,
        col(&h, "r_power", &p)?,
        col(&h, "r_penalty", &p)?,
    );
    Ok(rows.iter().map(|r| (r[cs], r[cp], r[cq])).collect())
}

/// Bin a curve into `bins` equal step ranges up to `max_step`: per bin the mean.
fn binned(curve: &[(f64, f64)], max_step: f64, bins: usize) -> Vec<Option<f64>> {
    let mut sum = vec![0.0; bins];
    let mut cnt = vec![0usize; bins];
    for &(s, v) in curve {
        if !v.is_finite() {
            continue;
        }
        let b = ((s / max_step * bins as f64) as usize).min(bins - 1);
        sum[b] += v;
        cnt[b] += 1;
    }
    (0..bins)
        .map(|b| (cnt[b] > 0).then(|| sum[b] / cnt[b] as f64))
        .collect()
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

/// Gather every finished run of the study in `out` (finished here or copied from elsewhere).
pub fn gather(out: &Path) -> Result<(Study, Vec<RunResult>)> {
    let study = Study::load(out)?;
    let mut results = Vec::new();
    for spec in study.runs() {
        if !run_finished(&study, out, &spec) {
            continue;
        }
        let dir = out.join("runs").join(&spec.name);
        let ed = study.eval_dir(&dir);
        let summary: eval::EvalSummary = read_toml(&ed.join("summary.toml"))?;
        let trained: Trained = read_toml(&dir.join("trained.toml"))?;
        let curve = training_curve(&dir)?;
        let tail = &curve[curve.len() - (curve.len() / 10).max(1)..];
        let final_r_power = tail.iter().map(|c| c.1).sum::<f64>() / tail.len() as f64;
        let n = summary.mean_yaw_deg.len();
        let (t, _, _, yaw) = eval_series(&ed, n)?;
        let first = t
            .iter()
            .position(|&x| x >= study.analysis_from_s)
            .unwrap_or(t.len());
        let dt = if t.len() > 1 { t[1] - t[0] } else { 10.0 };
        let yaw_an: Vec<Vec<f64>> = yaw.iter().map(|y| y[first..].to_vec()).collect();
        results.push(RunResult {
            yaw: yaw_activity(&yaw_an, dt),
            spec,
            eval: summary,
            wall_s: trained.wall_s,
            final_r_power,
        });
    }
    Ok((study, results))
}

/// The representative run of one Delta_max: the seed whose final training r_power is the
/// median of the seeds' (the lower median for an even count), as the paper shows "a single
/// set of representative agents".
pub fn representative<'a>(runs: &[&'a RunResult]) -> Option<&'a RunResult> {
    let mut v: Vec<&RunResult> = runs.to_vec();
    v.sort_by(|a, b| {
        a.final_r_power
            .total_cmp(&b.final_r_power)
            .then(a.spec.seed.cmp(&b.spec.seed))
    });
    v.get((v.len().max(1) - 1) / 2).copied()
}

/// Write `report.md`, `runs.csv`, `figures/` and `policies/` from whatever runs have
/// finished. Returns the report's path.
pub fn write_report(out: &Path, static_pts: &[StaticPoint]) -> Result<PathBuf> {
    let (study, results) = gather(out)?;
    if results.is_empty() {
        return Err(Error::Study(format!(
            "{}: no finished run to report on yet",
            out.display()
        )));
    }
    let base = study.base()?;
    let figs = out.join("figures");
    let pols = out.join("policies");
    std::fs::create_dir_all(&figs).at(&figs)?;
    std::fs::create_dir_all(&pols).at(&pols)?;
    let total_steps = study.run_config(&study.runs()[0], 1)?.train.total_steps as f64;

    // runs.csv: one line per finished run.
    let mut csv = String::from("run,delta_max,seed,power_gain,delta_rainflow_pct,delta_surrogate_pct,within_rainflow,within_surrogate,final_r_power,yaw_travel_deg_per_h,yaw_reversals_per_h,train_wall_s\n");
    for r in &results {
        let _ = writeln!(
            csv,
            "{},{},{},{:.6},{:.3},{:.3},{:.4},{:.4},{:.6},{:.1},{:.2},{:.1}",
            r.spec.name,
            delta_label(&r.spec.delta_max),
            r.spec.seed,
            r.eval.power_gain,
            r.eval.rainflow.delta_pct_mean,
            r.eval.surrogate.delta_pct_mean,
            r.eval.rainflow.within_limit,
            r.eval.surrogate.within_limit,
            r.final_r_power,
            r.yaw.travel_deg_per_h,
            r.yaw.reversals_per_h,
            r.wall_s
        );
    }
    std::fs::write(out.join("runs.csv"), csv).at(&out.join("runs.csv"))?;

    // Per Delta_max: its runs and representative.
    struct Group<'a> {
        label: String,
        limit: Option<f64>,
        runs: Vec<&'a RunResult>,
        rep: &'a RunResult,
    }
    let groups: Vec<Group> = study
        .delta_max
        .iter()
        .filter_map(|d| {
            let runs: Vec<&RunResult> = results.iter().filter(|r| r.spec.delta_max == *d).collect();
            representative(&runs).map(|rep| Group {
                label: delta_label(d),
                limit: d.pct(),
                runs,
                rep,
            })
        })
        .collect();

    let mut md = String::new();
    let total_wall: f64 = results.iter().map(|r| r.wall_s).sum();
    let _ = writeln!(
        md,
        "# The paper's study, reproduced with wakesteer\n\n\
         Generated by `trainer reproduce --report-only --out {}` from the run folders. \
         Base config `{}`; scale **{}** ({}); Delta_max {}; seeds {:?}. {} of {} runs finished. \
         Every run is evaluated through `runtime-nostd` on the unseen box seed {} ({} s after the \
         developed-flow spin-up, analysis region from {} s); DELs from the 10-minute \
         sliding-window rainflow DEL of the load model and from the surrogate, side by side. \
         Training wall time summed over the runs: {:.1} min.\n",
        out.display(),
        study.config_path,
        study.scale,
        if study.scale < 1.0 {
            "steps, reset interval, learning start and box pool scaled: a quick look, not the paper's study"
        } else {
            "the paper's lengths"
        },
        study
            .delta_max
            .iter()
            .map(delta_label)
            .collect::<Vec<_>>()
            .join(", "),
        study.seeds,
        results.len(),
        study.runs().len(),
        study.eval_box_seed,
        study.duration_s,
        study.analysis_from_s,
        total_wall / 60.0
    );

    // The static-yaw reference.
    let best_free = static_yaw::best_under(static_pts, None);
    let _ = writeln!(
        md,
        "## Results per Delta_max\n\n\
         Power gain: mean over the analysis region against the greedy baseline on the same box; \
         mean +- standard deviation over seeds, and the representative's (the seed with the \
         median final training r_power). Delta: mean max-to-max DEL increase over the analysis \
         region (mean over seeds); within: fraction of the analysis region with Delta <= \
         Delta_max. Yaw activity: the representative's, summed over turbines (the greedy \
         baseline holds zero offset: no travel, no reversals).\n\n\
         | Delta_max | seeds | power gain | representative | of the best static gain | Delta rainflow | Delta surrogate | within (rainflow / surrogate) | DEL change per turbine, rainflow (representative) | yaw travel | yaw reversals | training wall time per run |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in &groups {
        let gains: Vec<f64> = g.runs.iter().map(|r| 100.0 * r.eval.power_gain).collect();
        let (gm, gs) = mean_std(&gains);
        let m = |f: &dyn Fn(&RunResult) -> f64| {
            g.runs.iter().map(|r| f(r)).sum::<f64>() / g.runs.len() as f64
        };
        let best = static_yaw::best_under(static_pts, g.limit);
        let frac = best.map_or("-".into(), |b| {
            if b.power_gain > 0.0 {
                format!("{:.0} %", 100.0 * g.rep.eval.power_gain / b.power_gain)
            } else {
                "-".into()
            }
        });
        let dels: Vec<String> = g
            .rep
            .eval
            .rainflow
            .del_change
            .iter()
            .map(|d| format!("{:+.1} %", 100.0 * d))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {gm:+.2} +- {gs:.2} % | {:+.2} % (seed {}) | {frac} | {:+.1} pp | {:+.1} pp | {:.0} / {:.0} % | {} | {:.0} deg/h | {:.1} /h | {:.1} min |",
            g.label,
            g.runs.len(),
            100.0 * g.rep.eval.power_gain,
            g.rep.spec.seed,
            m(&|r| r.eval.rainflow.delta_pct_mean),
            m(&|r| r.eval.surrogate.delta_pct_mean),
            100.0 * m(&|r| r.eval.rainflow.within_limit),
            100.0 * m(&|r| r.eval.surrogate.within_limit),
            dels.join(" / "),
            g.rep.yaw.travel_deg_per_h,
            g.rep.yaw.reversals_per_h,
            m(&|r| r.wall_s) / 60.0
        );
    }
    md.push('\n');
    if static_pts.is_empty() {
        md.push_str("No static-yaw reference (the search was skipped).\n\n");
    } else {
        let _ = writeln!(
            md,
            "**Upper reference: the best static yaw** of the first two turbines on the same box \
             and protocol (third turbine at 0; grid at {} deg over +-{} deg, refined at {} deg \
             within half a coarse step of each objective's best; {} settings simulated; constraint: mean rainflow \
             Delta over the analysis region <= Delta_max):\n\n\
             | constraint | yaw WT0 / WT1 | power gain | Delta rainflow |\n|---|---|---|---|",
            study.static_coarse_deg,
            base.env.yaw_limit_deg,
            study.static_fine_deg,
            static_pts.len()
        );
        let mut lims: Vec<Option<f64>> = vec![None];
        lims.extend(study.delta_max.iter().filter_map(|d| d.pct().map(Some)));
        for l in lims {
            if let Some(b) = static_yaw::best_under(static_pts, l) {
                let _ = writeln!(
                    md,
                    "| {} | {:+.0} / {:+.0} deg | {:+.2} % | {:+.1} pp |",
                    l.map_or("none".into(), |x| format!("Delta <= {x} pp")),
                    b.yaw0_deg,
                    b.yaw1_deg,
                    100.0 * b.power_gain,
                    b.delta_rainflow_pct
                );
            }
        }
        md.push('\n');
    }

    // Figures.
    let bins = 60usize;
    let mut power_lines: Vec<NamedLine> = Vec::new();
    let mut penalty_lines: Vec<NamedLine> = Vec::new();
    for (k, g) in groups.iter().enumerate() {
        let curves: Vec<Vec<(f64, f64, f64)>> = g
            .runs
            .iter()
            .map(|r| training_curve(&out.join("runs").join(&r.spec.name)))
            .collect::<Result<_, _>>()?;
        for (lines, pick) in [(&mut power_lines, 1usize), (&mut penalty_lines, 2usize)] {
            let per_seed: Vec<Vec<Option<f64>>> = curves
                .iter()
                .map(|c| {
                    let v: Vec<(f64, f64)> = c
                        .iter()
                        .map(|x| (x.0, if pick == 1 { x.1 } else { x.2 }))
                        .collect();
                    binned(&v, total_steps, bins)
                })
                .collect();
            let mut mean = Vec::new();
            let mut lo = Vec::new();
            let mut hi = Vec::new();
            for b in 0..bins {
                let vals: Vec<f64> = per_seed.iter().filter_map(|s| s[b]).collect();
                if vals.is_empty() {
                    continue;
                }
                let x = (b as f64 + 0.5) * total_steps / bins as f64;
                mean.push((x, vals.iter().sum::<f64>() / vals.len() as f64));
                lo.push((x, vals.iter().cloned().fold(f64::INFINITY, f64::min)));
                hi.push((x, vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max)));
            }
            lines.push((
                format!("Delta_max {}: mean of {} seeds", g.label, g.runs.len()),
                k,
                false,
                mean,
            ));
            if g.runs.len() > 1 {
                lines.push((
                    format!("Delta_max {}: seed min / max", g.label),
                    k,
                    true,
                    lo,
                ));
                lines.push((String::new(), k, true, hi));
            }
        }
    }
    line_panels_png(
        &figs.join("training.png"),
        "cumulative environment steps",
        &[
            LinePanel {
                title: "r_power (farm power gain over the baseline), binned",
                y_label: "r_power",
                series: power_lines,
                hlines: vec![],
                shade: None,
            },
            LinePanel {
                title: "r_penalty, binned",
                y_label: "r_penalty",
                series: penalty_lines,
                hlines: vec![],
                shade: None,
            },
        ],
    )?;
    let mut power_panels = Vec::new();
    let mut yaw_panels = Vec::new();
    let titles: Vec<(String, String)> = groups
        .iter()
        .map(|g| {
            (
                format!(
                    "Delta_max {}: farm power, representative seed {}",
                    g.label, g.rep.spec.seed
                ),
                format!(
                    "Delta_max {}: commanded yaw, representative seed {}",
                    g.label, g.rep.spec.seed
                ),
            )
        })
        .collect();
    for (g, (tp, ty)) in groups.iter().zip(&titles) {
        let ed = study.eval_dir(&out.join("runs").join(&g.rep.spec.name));
        let n = g.rep.eval.mean_yaw_deg.len();
        let (t, pa, pb, yaw) = eval_series(&ed, n)?;
        let mw = |v: &[f64]| -> Vec<(f64, f64)> {
            t.iter().zip(v).map(|(&a, &b)| (a, b / 1000.0)).collect()
        };
        let shade = Some((study.analysis_from_s, t.last().copied().unwrap_or(0.0)));
        power_panels.push(LinePanel {
            title: tp,
            y_label: "farm power [MW]",
            series: vec![
                ("agents".into(), 0, false, mw(&pa)),
                ("greedy baseline".into(), 1, true, mw(&pb)),
            ],
            hlines: vec![],
            shade,
        });
        yaw_panels.push(LinePanel {
            title: ty,
            y_label: "yaw offset [deg]",
            series: yaw
                .iter()
                .enumerate()
                .map(|(i, y)| {
                    (
                        format!("WT{i}"),
                        i,
                        false,
                        t.iter().copied().zip(y.iter().copied()).collect(),
                    )
                })
                .collect(),
            hlines: vec![],
            shade,
        });
        for f in ["del_timeseries", "del_histogram"] {
            let src = ed.join(format!("{f}.png"));
            if src.exists() {
                std::fs::copy(&src, figs.join(format!("{f}_dmax-{}.png", g.label))).at(&src)?;
            }
        }
        let blob = out.join("runs").join(&g.rep.spec.name).join("policy.bin");
        std::fs::copy(&blob, pols.join(format!("dmax-{}.bin", g.label))).at(&blob)?;
    }
    line_panels_png(&figs.join("power.png"), "time [s]", &power_panels)?;
    line_panels_png(&figs.join("yaw.png"), "time [s]", &yaw_panels)?;
    if !static_pts.is_empty() {
        let mut series = vec![(
            "static yaw settings".to_string(),
            static_pts
                .iter()
                .map(|p| (p.delta_rainflow_pct, 100.0 * p.power_gain))
                .collect(),
        )];
        for g in &groups {
            series.push((
                format!("learned, Delta_max {}", g.label),
                g.runs
                    .iter()
                    .map(|r| (r.eval.rainflow.delta_pct_mean, 100.0 * r.eval.power_gain))
                    .collect(),
            ));
        }
        scatter_png(
            &figs.join("static_vs_learned.png"),
            &[ScatterPanel {
                title: "power gain against rainflow Delta: static settings and learned policies",
                x_label: "mean max-to-max Delta, rainflow [pp]",
                y_label: "farm power gain [%]",
                series,
                band: 0.0,
                relative_band: false,
                identity: false,
                vlines: study
                    .delta_max
                    .iter()
                    .filter_map(|d| d.pct().map(|l| (format!("Delta_max {l} pp"), l)))
                    .collect(),
            }],
        )?;
    }
    md.push_str(
        "## Figures\n\n\
         Training (the paper's training figure): r_power and r_penalty against cumulative \
         environment steps, binned, mean and seed range per Delta_max.\n\n\
         ![training](figures/training.png)\n\n\
         Farm power of the representative agents against the greedy baseline (analysis region \
         shaded):\n\n![power](figures/power.png)\n\n\
         Commanded yaw per turbine:\n\n![yaw](figures/yaw.png)\n\n",
    );
    if !static_pts.is_empty() {
        md.push_str(
            "Static yaw settings and learned policies, power against rainflow Delta:\n\n\
             ![static vs learned](figures/static_vs_learned.png)\n\n",
        );
    }
    for g in &groups {
        let _ = writeln!(
            md,
            "Delta_max {l}: per-turbine DEL (both estimators) with the limit and the analysis \
             region, and the Delta histograms with mean and 5/95 % (the paper's Fig. 4a/b):\n\n\
             ![DEL Delta_max {l}](figures/del_timeseries_dmax-{l}.png)\n\
             ![histogram Delta_max {l}](figures/del_histogram_dmax-{l}.png)\n",
            l = g.label
        );
    }

    // The paper's findings, checked.
    md.push_str("## The paper's findings, checked\n\n");
    let all_above = results.iter().all(|r| r.eval.power_gain > 0.0);
    let worst = results
        .iter()
        .map(|r| r.eval.power_gain)
        .fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        md,
        "1. *Every policy above the baseline's power*: {} (lowest gain of any run {:+.2} %).",
        if all_above {
            "**agrees**"
        } else {
            "**does not agree**"
        },
        100.0 * worst
    );
    let ordered: Vec<(f64, f64)> = groups
        .iter()
        .map(|g| {
            (
                g.limit.unwrap_or(f64::INFINITY),
                mean_std(&g.runs.iter().map(|r| r.eval.power_gain).collect::<Vec<_>>()).0,
            )
        })
        .collect();
    let mut sorted = ordered.clone();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let monotone = sorted.windows(2).all(|w| w[1].1 >= w[0].1);
    let _ = writeln!(
        md,
        "2. *Relaxed constraints give more power*: {} (mean gain by Delta_max: {}).",
        if monotone {
            "**agrees**"
        } else {
            "**does not agree**"
        },
        sorted
            .iter()
            .map(|(l, g)| format!(
                "{}: {:+.2} %",
                if l.is_finite() {
                    format!("{l}")
                } else {
                    "none".into()
                },
                100.0 * g
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let scaled_30k = 30_000.0 * study.scale;
    let mut active = Vec::new();
    for g in groups.iter().filter(|g| g.limit.is_some()) {
        // The last bin where the seeds' mean penalty is below -0.01 per step.
        let curves: Vec<Vec<(f64, f64)>> = g
            .runs
            .iter()
            .map(|r| {
                training_curve(&out.join("runs").join(&r.spec.name))
                    .map(|c| c.iter().map(|x| (x.0, x.2)).collect())
            })
            .collect::<Result<_, _>>()?;
        let per: Vec<Vec<Option<f64>>> = curves
            .iter()
            .map(|c| binned(c, total_steps, bins))
            .collect();
        let last_active = (0..bins)
            .filter(|&b| {
                let v: Vec<f64> = per.iter().filter_map(|s| s[b]).collect();
                !v.is_empty() && v.iter().sum::<f64>() / (v.len() as f64) < -0.01
            })
            .max()
            .map(|b| (b as f64 + 1.0) * total_steps / bins as f64);
        active.push((g.label.clone(), g.limit.unwrap_or(0.0), last_active));
    }
    let penalty_ok = active
        .iter()
        .all(|(_, l, last)| *l <= 10.0 || last.is_none_or(|s| s <= 1.5 * scaled_30k));
    let _ =
        writeln!(
        md,
        "3. *The penalty stops being active after about 30,000 steps except at 10 %*: {} (last \
         step range where the seeds' mean r_penalty is below -0.01: {}; 30,000 steps at this \
         scale are {:.0}).",
        if penalty_ok { "**agrees**" } else { "**does not agree**" },
        active
            .iter()
            .map(|(l, _, s)| format!(
                "{l} pp: {}",
                s.map_or("never".into(), |s| format!("{s:.0}"))
            ))
            .collect::<Vec<_>>()
            .join(", "),
        scaled_30k
    );
    let respected: Vec<String> = groups
        .iter()
        .filter(|g| g.limit.is_some_and(|l| l >= 20.0))
        .map(|g| {
            let l = g.limit.unwrap_or(0.0);
            let (rf, su) = (
                g.rep.eval.rainflow.delta_pct_mean,
                g.rep.eval.surrogate.delta_pct_mean,
            );
            format!(
                "{} pp: rainflow {rf:+.1} pp ({}), surrogate {su:+.1} pp ({})",
                g.label,
                if rf <= l { "respected" } else { "exceeded" },
                if su <= l { "respected" } else { "exceeded" }
            )
        })
        .collect();
    let resp_ok = groups
        .iter()
        .filter(|g| g.limit.is_some_and(|l| l >= 20.0))
        .all(|g| g.rep.eval.rainflow.delta_pct_mean <= g.limit.unwrap_or(0.0));
    let _ = writeln!(
        md,
        "4. *20 % and 30 % respected on the unseen box* (representative's mean Delta): {} ({}).",
        if respected.is_empty() {
            "not tested (no such Delta_max in this study)"
        } else if resp_ok {
            "**agrees** on the load model"
        } else {
            "**does not agree** on the load model"
        },
        respected.join("; ")
    );
    if let Some(g) = groups.iter().find(|g| g.limit.is_none()) {
        let d = &g.rep.eval.rainflow.del_change;
        let front_down = d.first().is_some_and(|&x| x < 0.0);
        let down_up = d.iter().skip(1).any(|&x| x > 0.0);
        let _ = writeln!(
            md,
            "5. *Front-turbine DEL down, downstream DEL up when unconstrained* (rainflow, \
             representative): {} (DEL change per turbine {}).",
            if front_down && down_up {
                "**agrees**"
            } else {
                "**does not agree**"
            },
            d.iter()
                .map(|x| format!("{:+.1} %", 100.0 * x))
                .collect::<Vec<_>>()
                .join(" / ")
        );
    }
    if let Some(b) = best_free {
        let _ = writeln!(
            md,
            "\nBeyond the paper: the best static setting gains {:+.2} % at {:+.0} / {:+.0} deg; \
             the learned unconstrained representative reaches {}.",
            100.0 * b.power_gain,
            b.yaw0_deg,
            b.yaw1_deg,
            groups.iter().find(|g| g.limit.is_none()).map_or(
                "- (no unconstrained run)".into(),
                |g| format!(
                    "{:.0} % of it",
                    100.0 * g.rep.eval.power_gain / b.power_gain.max(1e-9)
                )
            )
        );
    }
    let disc = out.join("discussion.md");
    if let Ok(text) = std::fs::read_to_string(&disc) {
        md.push_str("\n## Discussion\n\n");
        md.push_str(&text);
    }
    let _ = writeln!(
        md,
        "\n## Files\n\n`runs.csv` (one line per run), `static_yaw.csv` (every static setting \
         simulated), `policies/dmax-<Delta_max>.bin` (the representatives' blobs), \
         `study.toml` (the plan). The run folders (`runs/`) are not committed."
    );
    let p = out.join("report.md");
    std::fs::write(&p, md).at(&p)?;
    Ok(p)
}

/// A Slurm job-array script running the study in `out` unchanged on a cluster: one array task
/// per run (`trainer reproduce --out <out> --task <name>`), resources per task from the run
/// config, run from the current folder (relative paths in the config, such as the box cache,
/// resolve as here), and the report as a dependent job.
pub fn slurm_script(out: &Path, exe: &str, max_parallel: usize) -> Result<String> {
    let study = Study::load(out)?;
    let runs = study.runs();
    let cfg = study.run_config(&runs[0], 2)?;
    // Memory: the replay buffers (f32: obs, next obs, action, reward, done per transition),
    // the networks, and the page cache of the box pool (memory-mapped, read-only).
    let per_transition = 4 * (2 * wakesteer_export::runtime::OBS_DIM + 3);
    let buffers_gib = (cfg.env.n_turbines
        * cfg.sac.buffer_size.min(cfg.train.total_steps)
        * per_transition) as f64
        / (1u64 << 30) as f64;
    let [nx, ny, nz] = cfg.env.box_grid;
    let box_gib = (nx * ny * nz * 3 * 4) as f64 / (1u64 << 30) as f64;
    let mem_gib = (2.0 + buffers_gib + box_gib * cfg.env.box_pool as f64).ceil() as usize;
    // Time: 11-28 min per paper run measured on this project's 2-core machine (alone, and
    // two at a time); 36 min leaves room for a slower node.
    let minutes = ((36.0 * cfg.train.total_steps as f64 / 150_000.0).ceil() as usize).max(10);
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    let o = out.display();
    Ok(format!(
        "#!/bin/bash\n\
         # Generated by `trainer reproduce --slurm`: the study in {o} ({n} runs) as a Slurm job array.\n\
         # Submit:  sbatch <this file>\n\
         # Then:    sbatch --dependency=afterany:<array job id> --wrap \"{exe} reproduce --out {o} --report-only\"\n\
         # A task that is killed or times out resumes from its checkpoint when resubmitted; finished\n\
         # runs are skipped. Every task writes only under {o}/runs/<name>/.\n\
         #SBATCH --job-name=wakesteer-study\n\
         #SBATCH --array=0-{last}%{par}\n\
         #SBATCH --cpus-per-task=2\n\
         #SBATCH --mem={mem_gib}G\n\
         #SBATCH --time={minutes}\n\
         #SBATCH --output={o}/runs/slurm-%A_%a.log\n\
         #SBATCH --chdir={cwd}\n\
         set -euo pipefail\n\
         RUNS=({list})\n\
         srun {exe} reproduce --out {o} --task \"${{RUNS[$SLURM_ARRAY_TASK_ID]}}\" --threads \"${{SLURM_CPUS_PER_TASK:-2}}\"\n",
        n = runs.len(),
        last = runs.len() - 1,
        par = max_parallel.max(1),
        list = names.join(" "),
        cwd = std::env::current_dir().at(Path::new("."))?.display(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_as_lists_and_ranges() {
        assert_eq!(parse_seeds("1-3,7").unwrap(), vec![1, 2, 3, 7]);
        assert_eq!(parse_seeds("5").unwrap(), vec![5]);
        assert!(parse_seeds("3-1").is_err());
        assert!(parse_seeds("a").is_err());
        assert!(parse_seeds("").is_err());
        let d = parse_delta_max_list("10, none").unwrap();
        assert_eq!(d[0], DeltaMax::Pct(10.0));
        assert_eq!(delta_label(&d[1]), "none");
    }

    #[test]
    fn yaw_activity_counts_travel_and_reversals() {
        // 0 -> 5 -> 5 -> 2 -> 4: travel 5 + 3 + 2 = 10 deg, reversals 2 (up, down, up),
        // over 4 intervals of 900 s = 1 h.
        let a = yaw_activity(&[vec![0.0, 5.0, 5.0, 2.0, 4.0]], 900.0);
        assert!((a.travel_deg_per_h - 10.0).abs() < 1e-12);
        assert!((a.reversals_per_h - 2.0).abs() < 1e-12);
        // A held yaw: nothing.
        let b = yaw_activity(&[vec![3.0; 10]], 10.0);
        assert_eq!(b, YawActivity::default());
    }

    #[test]
    fn representative_is_the_median_seed() {
        let mk = |seed: u64, r: f64| RunResult {
            spec: RunSpec {
                name: format!("s{seed}"),
                delta_max: DeltaMax::Pct(20.0),
                seed,
            },
            eval: eval::EvalSummary {
                power_gain: 0.0,
                del_change: vec![],
                delta_pct_mean: 0.0,
                within_limit: 1.0,
                mean_yaw_deg: vec![],
                surrogate: Default::default(),
                rainflow: Default::default(),
                spin_up_s: 0.0,
                analysis_steps: 0,
                non_ok_steps: 0,
            },
            wall_s: 0.0,
            final_r_power: r,
            yaw: YawActivity::default(),
        };
        let runs = [mk(1, 0.3), mk(2, 0.1), mk(3, 0.2)];
        let refs: Vec<&RunResult> = runs.iter().collect();
        assert_eq!(representative(&refs).unwrap().spec.seed, 3);
        let two: Vec<&RunResult> = runs[..2].iter().collect();
        assert_eq!(representative(&two).unwrap().spec.seed, 2, "lower median");
    }
}
