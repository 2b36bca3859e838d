//! `wakesteer._native`: the Rust side of the Python package. It wraps the trainer's
//! environment (the same `Episodes` and `FarmEnv` the trainer steps, so the same seed gives
//! the same bits), the runtime's `Controller`, and blob export; the Python modules
//! `wakesteer.env` and `wakesteer.gym` turn these into PettingZoo and Gymnasium
//! environments. No libtorch: the trainer is built without its `torch` feature.
//!
//! Actions and episodes follow the trainer's rules (`wakesteer_env::actions`): one
//! finite action per agent (finite values outside [-1, 1] clamped), boxes from the pool, no
//! step before a reset or after a truncation. Observations cross as little-endian f32 bytes
//! in a `bytearray` (`numpy.frombuffer` reads them writable, without a further copy);
//! stepping releases the GIL, and `VectorEnv` steps its environments on persistent worker
//! threads.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes, PyDict, PyList, PyTuple};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex};
use wakesteer_env::actions::{check_actions, check_box, check_step, ActionError};
use wakesteer_env::config::{Config, LagrangianConfig};
use wakesteer_env::env::{header_for, FarmEnv, StepResult};
use wakesteer_env::episodes::Episodes;
use wakesteer_export::runtime::{Activation, OBS_DIM};
use wakesteer_export::{build_blob, ActorSpec, AlignedBytes, LayerSpec, PolicySpec, Provenance};

fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn runtime_err(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A Python value as TOML (a dict is a table: nested keys such as `wake={"deficit": ...}`).
fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(toml::Value::Boolean(b));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(l) = v.downcast::<PyList>() {
        return Ok(toml::Value::Array(
            l.iter().map(|x| to_toml(&x)).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(l) = v.downcast::<PyTuple>() {
        return Ok(toml::Value::Array(
            l.iter().map(|x| to_toml(&x)).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(d) = v.downcast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    Err(value_err(format!("cannot use {v} in a config")))
}

/// Put `value` at `path` in `table`; tables merge key by key (an override of `env.wake`
/// keeps the file's other wake keys).
fn merge(table: &mut toml::Table, path: &[String], value: toml::Value) -> PyResult<()> {
    let (first, rest) = path.split_first().expect("a key");
    if rest.is_empty() {
        match (table.get_mut(first), value) {
            (Some(toml::Value::Table(old)), toml::Value::Table(new)) => {
                for (k, v) in new {
                    merge(old, &[k], v)?;
                }
            }
            (_, v) => {
                table.insert(first.clone(), v);
            }
        }
        return Ok(());
    }
    let sub = table
        .entry(first.clone())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let sub = sub
        .as_table_mut()
        .ok_or_else(|| value_err(format!("config: {first} is not a table")))?;
    merge(sub, rest, value)
}

const SECTIONS: [&str; 4] = ["env", "sac", "train", "lagrangian"];

/// The full path of an override key: `section.key[.sub...]`, or a bare `key[.sub...]` of
/// `env`, `sac`, `train` or `lagrangian` (the first that has it).
fn override_path(key: &str, value: &toml::Value) -> PyResult<Vec<String>> {
    let parts: Vec<String> = key.split('.').map(str::to_string).collect();
    if parts.iter().any(String::is_empty) {
        return Err(value_err(format!("config key {key:?}: empty part")));
    }
    if parts.len() >= 2 && SECTIONS.contains(&parts[0].as_str()) {
        return Ok(parts);
    }
    let mut defaults = toml::Table::try_from(Config::default()).map_err(runtime_err)?;
    defaults.insert(
        "lagrangian".into(),
        toml::Value::Table(
            toml::Table::try_from(LagrangianConfig::default()).map_err(runtime_err)?,
        ),
    );
    let has = |s: &str| {
        defaults
            .get(s)
            .and_then(|t| t.as_table())
            .is_some_and(|t| t.contains_key(&parts[0]))
    };
    // Keys left out of the saved config at their defaults: the section whose parser takes it.
    let takes = |s: &str| {
        let mut t = toml::Table::new();
        let mut inner = toml::Table::new();
        inner.insert(parts[0].clone(), value.clone());
        t.insert(s.to_string(), toml::Value::Table(inner));
        toml::Value::Table(t).try_into::<Config>().is_ok()
    };
    let section = SECTIONS
        .into_iter()
        .find(|s| has(s))
        .or_else(|| {
            (parts.len() == 1)
                .then(|| SECTIONS.into_iter().find(|s| takes(s)))
                .flatten()
        })
        .ok_or_else(|| value_err(format!("unknown config key {key:?}")))?;
    let mut path = vec![section.to_string()];
    path.extend(parts);
    Ok(path)
}

/// The per-user box cache: `$WAKESTEER_BOX_CACHE`, else `$XDG_CACHE_HOME/wakesteer/boxes`,
/// else `~/.cache/wakesteer/boxes`, else `boxes` in the temp folder.
fn user_box_cache() -> String {
    if let Some(d) = std::env::var_os("WAKESTEER_BOX_CACHE") {
        return d.to_string_lossy().into_owned();
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|d| !d.is_empty())
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::Path::new(&h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    base.join("wakesteer").join("boxes").display().to_string()
}

/// The config file (or the defaults) with `overrides` applied (keys as in
/// [`override_path`], dict values merged as tables); unknown keys are refused by the config's
/// own parser and every value by `Config::validate`. The box cache is the per-user folder
/// unless the file gives an absolute path or the overrides give `box_cache`.
fn load_config(path: Option<&str>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Config> {
    let text = match path {
        Some(p) => std::fs::read_to_string(p).map_err(|e| value_err(format!("{p}: {e}")))?,
        None => String::new(),
    };
    let mut table: toml::Table = toml::from_str(&text).map_err(value_err)?;
    let mut cache_given = table
        .get("env")
        .and_then(|e| e.get("box_cache"))
        .and_then(|c| c.as_str())
        .is_some_and(|c| std::path::Path::new(c).is_absolute());
    if let Some(o) = overrides {
        for (k, v) in o.iter() {
            let key: String = k.extract()?;
            let value = to_toml(&v)?;
            let path = override_path(&key, &value)?;
            if path == ["env", "box_cache"] {
                cache_given = true;
            }
            merge(&mut table, &path, value)?;
        }
    }
    if !cache_given {
        merge(
            &mut table,
            &["env".into(), "box_cache".into()],
            toml::Value::String(user_box_cache()),
        )?;
    }
    let text = toml::to_string(&table).map_err(runtime_err)?;
    let mut cfg = Config::from_toml(&text).map_err(value_err)?;
    // Outside the repository the default surrogate path does not exist: use the copy built
    // into the module (the same file, bit for bit).
    let default = Config::default().env.surrogate;
    if cfg.env.surrogate == default && !std::path::Path::new(&cfg.env.surrogate).exists() {
        let dir = std::env::temp_dir().join(format!("wakesteer-{}", env!("CARGO_PKG_VERSION")));
        let file = dir.join("del_surrogate.bin");
        let stale = std::fs::read(&file).map_or(true, |b| b != SHIPPED_SURROGATE);
        if stale {
            std::fs::create_dir_all(&dir)
                .map_err(|e| runtime_err(format!("{}: {e}", dir.display())))?;
            // Write under a process-unique name, then rename (parallel workers).
            let tmp = dir.join(format!("del_surrogate.bin.{}", std::process::id()));
            std::fs::write(&tmp, SHIPPED_SURROGATE)
                .and_then(|_| std::fs::rename(&tmp, &file))
                .map_err(|e| runtime_err(format!("{}: {e}", file.display())))?;
        }
        cfg.env.surrogate = file.display().to_string();
    }
    Ok(cfg)
}

/// The repository's DEL surrogate, built in.
const SHIPPED_SURROGATE: &[u8] = include_bytes!("../../sim/data/del_surrogate.bin");

fn obs_bytes<'py>(py: Python<'py>, obs: &[[f32; OBS_DIM]]) -> Bound<'py, PyByteArray> {
    let mut b = Vec::with_capacity(obs.len() * OBS_DIM * 4);
    for v in obs.iter().flatten() {
        b.extend_from_slice(&v.to_le_bytes());
    }
    PyByteArray::new(py, &b)
}

/// Python's actions (f64) as the environment's: finite values clamped to [-1, 1] (in f64,
/// so 1e300 is 1, not inf), then the trainer's rules (one per agent, all finite).
fn prepare_actions(actions: &[f64], n_agents: usize) -> Result<Vec<f32>, ActionError> {
    let a: Vec<f32> = actions
        .iter()
        .map(|&v| {
            if v.is_finite() {
                v.clamp(-1.0, 1.0) as f32
            } else {
                v as f32
            }
        })
        .collect();
    check_actions(&a, n_agents)?;
    Ok(a)
}

fn info<'py>(py: Python<'py>, env: &FarmEnv, r: &StepResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let t = env.agents_farm().turbines();
    d.set_item("power_kw", t.iter().map(|x| x.power_kw).collect::<Vec<_>>())?;
    d.set_item(
        "yaw_deg",
        t.iter().map(|x| x.actuator.yaw_deg).collect::<Vec<_>>(),
    )?;
    d.set_item("farm_power_kw", r.power_agent_kw)?;
    d.set_item("baseline_power_kw", r.power_baseline_kw)?;
    d.set_item("r_power", r.reward.r_power)?;
    d.set_item("r_penalty", r.reward.r_penalty)?;
    d.set_item("delta_pct", r.reward.delta_pct)?;
    d.set_item("del_agent_knm", r.del_agent.clone())?;
    d.set_item("del_baseline_knm", r.del_baseline.clone())?;
    Ok(d)
}

/// One multi-agent farm environment (agents' farm and greedy baseline in lock-step).
#[pyclass(module = "wakesteer._native")]
struct Env {
    cfg: Config,
    episodes: Episodes,
    env: Option<FarmEnv>,
    /// Steps since the last reset.
    steps: usize,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (config=None, overrides=None))]
    fn new(config: Option<&str>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg = load_config(config, overrides)?;
        let episodes = Episodes::lazy(&cfg).map_err(value_err)?;
        Ok(Env {
            cfg,
            episodes,
            env: None,
            steps: 0,
        })
    }

    /// Agents (turbines).
    #[getter]
    fn n_agents(&self) -> usize {
        self.cfg.env.n_turbines
    }

    /// Observation length per agent.
    #[getter]
    fn obs_dim(&self) -> usize {
        OBS_DIM
    }

    /// Boxes in the config's pool.
    #[getter]
    fn pool_len(&self) -> usize {
        self.episodes.pool_len()
    }

    /// Control steps per episode (`env.reset_interval`).
    #[getter]
    fn reset_interval(&self) -> usize {
        self.cfg.env.reset_interval
    }

    /// Steps since the last reset.
    #[getter]
    fn steps(&self) -> usize {
        self.steps
    }

    /// The resolved config as TOML.
    #[getter]
    fn config_toml(&self) -> PyResult<String> {
        toml::to_string(&self.cfg).map_err(runtime_err)
    }

    /// The box cache folder in use.
    #[getter]
    fn box_cache(&self) -> String {
        self.cfg.env.box_cache.clone()
    }

    /// Pool box of a seeded reset.
    fn box_for_seed(&self, seed: u64) -> usize {
        self.episodes.box_for_seed(seed)
    }

    /// Start an episode on pool box `box_index` (developed flow, warm-up done); returns the
    /// observations (f32 bytes, n_agents x obs_dim). A box outside the pool: ValueError.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        box_index: usize,
    ) -> PyResult<Bound<'py, PyByteArray>> {
        check_box(box_index, self.episodes.pool_len()).map_err(value_err)?;
        let episodes = &mut self.episodes;
        let env = py
            .allow_threads(|| episodes.episode(box_index))
            .map_err(runtime_err)?;
        let obs = obs_bytes(py, &env.observation());
        self.env = Some(env);
        self.steps = 0;
        Ok(obs)
    }

    /// RuntimeError if the episode cannot take a step (before a reset, after the truncation).
    fn check_step(&self) -> PyResult<()> {
        check_step(
            self.env.as_ref().map(|_| self.steps),
            self.cfg.env.reset_interval,
        )
        .map_err(runtime_err)
    }

    /// One control interval: (observations, shared reward, truncated, info). Not one finite
    /// action per agent: ValueError; before a reset or after the truncation: RuntimeError.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<f64>,
    ) -> PyResult<(Bound<'py, PyByteArray>, f64, bool, Bound<'py, PyDict>)> {
        let actions = prepare_actions(&actions, self.cfg.env.n_turbines).map_err(value_err)?;
        check_step(
            self.env.as_ref().map(|_| self.steps),
            self.cfg.env.reset_interval,
        )
        .map_err(runtime_err)?;
        let env = self.env.as_mut().expect("checked");
        let r = py
            .allow_threads(|| env.step(&actions))
            .map_err(runtime_err)?;
        self.steps += 1;
        let i = info(py, env, &r)?;
        Ok((obs_bytes(py, &r.obs), r.reward.r_total, r.truncated, i))
    }

    /// One control interval driven by the turbines' runtime controllers (one per agent, in
    /// order): each gets the SCADA sample the trainer's evaluation gives it (the farm's
    /// mean nacelle wind, its turbine's yaw) and its yaw-offset command is the setpoint.
    /// Returns step's four values and each controller's (status, raw action).
    #[allow(clippy::type_complexity)]
    fn step_controllers<'py>(
        &mut self,
        py: Python<'py>,
        mut controllers: Vec<PyRefMut<'py, Controller>>,
    ) -> PyResult<(
        Bound<'py, PyByteArray>,
        f64,
        bool,
        Bound<'py, PyDict>,
        Vec<(String, f32)>,
    )> {
        let n = self.cfg.env.n_turbines;
        if controllers.len() != n {
            return Err(value_err(format!(
                "{} controllers for {n} agents: one per turbine, in order",
                controllers.len()
            )));
        }
        self.check_step()?;
        let env = self.env.as_mut().expect("checked");
        let (ws, wd) = FarmEnv::global_wind(env.agents_farm());
        let mut cmds = Vec::with_capacity(n);
        let setpoints: Vec<f64> = controllers
            .iter_mut()
            .enumerate()
            .map(|(t, c)| {
                let yaw = env.agents_farm().turbines()[t].actuator.yaw_deg;
                let cmd = c.inner.step(&wakesteer_export::runtime::ScadaSample {
                    wind_speed_ms: ws as f32,
                    wind_direction_deg: wd as f32,
                    yaw_offset_deg: yaw as f32,
                });
                cmds.push((format!("{:?}", cmd.status).to_lowercase(), cmd.action));
                cmd.yaw_offset_deg as f64
            })
            .collect();
        let r = py
            .allow_threads(|| env.step_setpoints(&setpoints))
            .map_err(runtime_err)?;
        self.steps += 1;
        let i = info(py, env, &r)?;
        Ok((
            obs_bytes(py, &r.obs),
            r.reward.r_total,
            r.truncated,
            i,
            cmds,
        ))
    }
}

/// One vector step: every environment stepped once, claimed one at a time by whichever
/// thread is free (the calling one and the workers), so a worker the OS does not schedule
/// holds up at most the one environment it has claimed, and the calling thread steps the
/// rest itself.
struct Job {
    envs: Arc<Vec<Mutex<FarmEnv>>>,
    actions: Vec<f32>,
    n_agents: usize,
    next: AtomicUsize,
    results: Vec<Mutex<Option<Result<StepResult, String>>>>,
    done: Mutex<usize>,
    all_done: Condvar,
}

impl Job {
    /// Step environments until none is left unclaimed.
    fn work(&self) {
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            if i >= self.envs.len() {
                return;
            }
            let a = &self.actions[i * self.n_agents..(i + 1) * self.n_agents];
            // A panic is caught so that the step's count still completes (no thread waits
            // forever) and reported as this environment's error.
            let r = match self.envs[i].lock() {
                Ok(mut e) => {
                    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| e.step(a))) {
                        Ok(r) => r.map_err(|x| x.to_string()),
                        Err(_) => Err(format!("environment {i}: its step panicked")),
                    }
                }
                Err(_) => Err("an environment's lock is poisoned".to_string()),
            };
            *self.results[i].lock().expect("result slot") = Some(r);
            let mut d = self.done.lock().expect("done count");
            *d += 1;
            if *d == self.envs.len() {
                self.all_done.notify_all();
            }
        }
    }

    /// Wait until every environment has been stepped.
    fn wait(&self) {
        let mut d = self.done.lock().expect("done count");
        while *d < self.envs.len() {
            d = self.all_done.wait(d).expect("done count");
        }
    }
}

/// A persistent thread that takes part in every vector step.
struct Worker {
    tx: Option<mpsc::Sender<Arc<Job>>>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl Worker {
    fn spawn(k: usize) -> Self {
        let (tx, rx) = mpsc::channel::<Arc<Job>>();
        let handle = std::thread::Builder::new()
            .name(format!("wakesteer-vec-{k}"))
            .spawn(move || {
                while let Ok(job) = rx.recv() {
                    job.work();
                }
            })
            .expect("spawn a worker thread");
        Worker {
            tx: Some(tx),
            handle: Some(handle),
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.tx.take();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// `n` environments of one config stepped together (GIL released) by the calling thread and
/// persistent worker threads (one per further core), each taking the next environment not
/// yet stepped. An
/// environment whose episode is truncated starts the next one on the next seed's box at once
/// (its last observation is returned as the final observation).
#[pyclass(module = "wakesteer._native")]
struct VectorEnv {
    cfg: Config,
    episodes: Episodes,
    envs: Arc<Vec<Mutex<FarmEnv>>>,
    workers: Vec<Worker>,
    n: usize,
    next_seed: u64,
    obs: Vec<[f32; OBS_DIM]>,
    boxes: Vec<usize>,
}

#[pymethods]
impl VectorEnv {
    #[new]
    #[pyo3(signature = (n, config=None, overrides=None, seed=0, threads=None))]
    fn new(
        py: Python<'_>,
        n: usize,
        config: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
        seed: u64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(value_err("VectorEnv needs n >= 1"));
        }
        let cfg = load_config(config, overrides)?;
        let episodes = Episodes::lazy(&cfg).map_err(value_err)?;
        let threads = threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()))
            .clamp(1, n);
        let mut v = VectorEnv {
            cfg,
            episodes,
            envs: Arc::new(Vec::new()),
            workers: Vec::new(),
            n,
            next_seed: seed,
            obs: Vec::new(),
            boxes: Vec::new(),
        };
        let envs = py.allow_threads(|| v.draw_all(seed))?;
        v.distribute(envs, threads);
        Ok(v)
    }

    /// Environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n
    }

    /// Agents per environment.
    #[getter]
    fn n_agents(&self) -> usize {
        self.cfg.env.n_turbines
    }

    /// Threads stepping (the calling one and the workers).
    #[getter]
    fn threads(&self) -> usize {
        1 + self.workers.len()
    }

    /// The resolved config as TOML.
    #[getter]
    fn config_toml(&self) -> PyResult<String> {
        toml::to_string(&self.cfg).map_err(runtime_err)
    }

    /// Each environment's pool box.
    #[getter]
    fn boxes(&self) -> Vec<usize> {
        self.boxes.clone()
    }

    /// Current observations (f32 bytes, num_envs x n_agents x obs_dim).
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyByteArray> {
        obs_bytes(py, &self.obs)
    }

    /// New episodes for every environment, on the boxes of seeds `seed, seed + 1, ...`
    /// (the constructor's `seed` continued if None); returns the observations.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyByteArray>> {
        let seed = seed.unwrap_or(self.next_seed);
        let threads = self.threads();
        let envs = py.allow_threads(|| self.draw_all(seed))?;
        self.workers.clear();
        self.distribute(envs, threads);
        Ok(obs_bytes(py, &self.obs))
    }

    /// Step every environment with its row of `actions` (num_envs x n_agents, row-major):
    /// (observations, rewards, truncated, final observations, infos); a truncated
    /// environment's observation is its next episode's first, and its row of the final
    /// observations the episode's last (other rows: the same as the observations).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<f64>,
    ) -> PyResult<(
        Bound<'py, PyByteArray>,
        Vec<f64>,
        Vec<bool>,
        Bound<'py, PyByteArray>,
        Bound<'py, PyDict>,
    )> {
        let na = self.cfg.env.n_turbines;
        if actions.len() != na * self.n {
            return Err(value_err(format!(
                "{} actions for {} environments x {na} agents: give an array ({}, {na})",
                actions.len(),
                self.n,
                self.n
            )));
        }
        let mut acts = Vec::with_capacity(actions.len());
        for (i, row) in actions.chunks(na).enumerate() {
            acts.extend(
                prepare_actions(row, na).map_err(|e| value_err(format!("environment {i}: {e}")))?,
            );
        }
        let job = Arc::new(Job {
            envs: self.envs.clone(),
            actions: acts,
            n_agents: na,
            next: AtomicUsize::new(0),
            results: (0..self.n).map(|_| Mutex::new(None)).collect(),
            done: Mutex::new(0),
            all_done: Condvar::new(),
        });
        for w in &self.workers {
            w.tx.as_ref()
                .expect("running")
                .send(job.clone())
                .map_err(|_| runtime_err("a VectorEnv worker thread stopped"))?;
        }
        py.allow_threads(|| {
            job.work();
            job.wait();
        });
        let results: Vec<Result<StepResult, String>> = job
            .results
            .iter()
            .map(|r| {
                r.lock()
                    .expect("result slot")
                    .take()
                    .unwrap_or_else(|| Err("an environment was not stepped".into()))
            })
            .collect();
        let mut final_obs = Vec::with_capacity(self.n * na);
        let (mut rewards, mut truncated) = (Vec::new(), Vec::new());
        let d = PyDict::new(py);
        let (mut fp, mut bp, mut rp, mut rpen, mut delta) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut results_ok = Vec::with_capacity(self.n);
        for r in results {
            results_ok.push(r.map_err(runtime_err)?);
        }
        for (i, r) in results_ok.into_iter().enumerate() {
            rewards.push(r.reward.r_total);
            truncated.push(r.truncated);
            fp.push(r.power_agent_kw);
            bp.push(r.power_baseline_kw);
            rp.push(r.reward.r_power);
            rpen.push(r.reward.r_penalty);
            delta.push(r.reward.delta_pct);
            final_obs.extend_from_slice(&r.obs);
            self.obs[i * na..(i + 1) * na].copy_from_slice(&r.obs);
        }
        for (i, &t) in truncated.iter().enumerate() {
            if t {
                let seed = self.next_seed;
                self.next_seed += 1;
                let k = self.episodes.box_for_seed(seed);
                let episodes = &mut self.episodes;
                let e = py
                    .allow_threads(|| episodes.episode(k))
                    .map_err(runtime_err)?;
                self.obs[i * na..(i + 1) * na].copy_from_slice(&e.observation());
                self.boxes[i] = k;
                self.put(i, e)?;
            }
        }
        d.set_item("farm_power_kw", fp)?;
        d.set_item("baseline_power_kw", bp)?;
        d.set_item("r_power", rp)?;
        d.set_item("r_penalty", rpen)?;
        d.set_item("delta_pct", delta)?;
        d.set_item("box", self.boxes.clone())?;
        Ok((
            obs_bytes(py, &self.obs),
            rewards,
            truncated,
            obs_bytes(py, &final_obs),
            d,
        ))
    }
}

impl VectorEnv {
    /// The episodes of seeds `seed .. seed + n` (sets the observations, boxes and next seed).
    fn draw_all(&mut self, seed: u64) -> PyResult<Vec<FarmEnv>> {
        let mut envs = Vec::with_capacity(self.n);
        self.obs.clear();
        self.boxes.clear();
        for s in seed..seed + self.n as u64 {
            let k = self.episodes.box_for_seed(s);
            let e = self.episodes.episode(k).map_err(runtime_err)?;
            self.obs.extend(e.observation());
            self.boxes.push(k);
            envs.push(e);
        }
        self.next_seed = seed + self.n as u64;
        Ok(envs)
    }

    /// The environments, shared by the calling thread and `threads - 1` workers.
    fn distribute(&mut self, envs: Vec<FarmEnv>, threads: usize) {
        self.envs = Arc::new(envs.into_iter().map(Mutex::new).collect());
        self.workers = (1..threads).map(Worker::spawn).collect();
    }

    /// Put environment `i` in its slot (no step is running: the last one has finished).
    fn put(&mut self, i: usize, e: FarmEnv) -> PyResult<()> {
        *self.envs[i]
            .lock()
            .map_err(|_| runtime_err("an environment's lock is poisoned"))? = e;
        Ok(())
    }
}

/// (bytes of one box, box files needed, those missing, pool size, cache folder).
type BoxPlan = (u64, Vec<String>, Vec<String>, usize, String);

/// The boxes a set of reset seeds opens: (bytes of one box, distinct box files, those not in
/// the cache yet), for the memory and disk estimate before building many environments.
#[pyfunction]
#[pyo3(signature = (seeds, config=None, overrides=None))]
fn box_plan(
    seeds: Vec<u64>,
    config: Option<&str>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<BoxPlan> {
    let cfg = load_config(config, overrides)?;
    let episodes = Episodes::lazy(&cfg).map_err(value_err)?;
    let spec = wakesteer_env::episodes::box_spec(&cfg);
    let g = &spec.grid;
    let box_bytes = (g.nx * g.ny * g.nz * 3 * 4) as u64;
    let dir = std::path::Path::new(&cfg.env.box_cache);
    let paths = wakesteer_sim::pool::pool_paths(dir, &spec, cfg.env.box_pool, cfg.env.box_seed);
    let mut ks: Vec<usize> = seeds.iter().map(|&s| episodes.box_for_seed(s)).collect();
    ks.sort_unstable();
    ks.dedup();
    let needed: Vec<String> = ks.iter().map(|&k| paths[k].display().to_string()).collect();
    let missing = ks
        .iter()
        .filter(|&&k| !paths[k].exists())
        .map(|&k| paths[k].display().to_string())
        .collect();
    Ok((
        box_bytes,
        needed,
        missing,
        cfg.env.box_pool,
        cfg.env.box_cache.clone(),
    ))
}

/// A policy blob, checked by the runtime. The policy borrows its bytes, which it owns (as
/// do its controllers): freed when the last of them goes.
#[pyclass(module = "wakesteer._native")]
struct Policy {
    // Declared before `bytes`: dropped first.
    policy: wakesteer_export::runtime::Policy<'static>,
    bytes: Arc<AlignedBytes>,
}

/// `bytes` borrowed for as long as the `Arc` lives: its heap buffer never moves, and every
/// holder of the borrow keeps a clone of the `Arc` and drops the borrow first.
fn extend(bytes: &Arc<AlignedBytes>) -> &'static [u8] {
    let b: &[u8] = bytes.as_bytes();
    // SAFETY: see above; the words vector is never written after construction.
    unsafe { std::slice::from_raw_parts(b.as_ptr(), b.len()) }
}

#[pymethods]
impl Policy {
    /// Read and validate a blob file.
    #[staticmethod]
    fn from_file(path: &str) -> PyResult<Self> {
        let b = std::fs::read(path).map_err(|e| value_err(format!("{path}: {e}")))?;
        Self::from_bytes(&b)
    }

    /// Validate blob bytes.
    #[staticmethod]
    fn from_bytes(bytes: &[u8]) -> PyResult<Self> {
        let owned = Arc::new(AlignedBytes::new(bytes));
        let policy =
            wakesteer_export::runtime::Policy::from_bytes(extend(&owned)).map_err(value_err)?;
        Ok(Policy {
            policy,
            bytes: owned,
        })
    }

    /// Turbines that have an actor.
    #[getter]
    fn turbines(&self) -> Vec<usize> {
        self.policy
            .actors()
            .iter()
            .map(|a| a.turbine as usize)
            .collect()
    }

    /// The blob's bytes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, self.bytes.as_bytes())
    }

    /// The blob's summary (as `trainer inspect` prints it).
    fn summary(&self) -> String {
        wakesteer_export::summary(&self.policy, self.bytes.as_bytes().len())
    }

    /// The runtime controller of `turbine`.
    fn controller(&self, turbine: u8) -> PyResult<Controller> {
        let c =
            wakesteer_export::runtime::Controller::new(&self.policy, turbine).map_err(value_err)?;
        Ok(Controller {
            inner: c,
            _bytes: self.bytes.clone(),
        })
    }

    /// Pickling: the blob's bytes.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(PyObject, (Bound<'py, PyBytes>,))> {
        let py = slf.py();
        let f = py.get_type::<Policy>().getattr("from_bytes")?.unbind();
        Ok((f, (slf.borrow().to_bytes(py),)))
    }
}

/// The turbine's controller: exactly the code that runs on the Cortex-M4F.
#[pyclass(module = "wakesteer._native")]
struct Controller {
    // Declared before `_bytes`: dropped first.
    inner: wakesteer_export::runtime::Controller<'static>,
    _bytes: Arc<AlignedBytes>,
}

#[pymethods]
impl Controller {
    /// One SCADA sample (wind speed m/s, wind direction deg, current yaw offset deg):
    /// (yaw-offset setpoint deg, status, raw action).
    fn step(&mut self, ws: f32, wd: f32, yaw: f32) -> (f32, String, f32) {
        let c = self.inner.step(&wakesteer_export::runtime::ScadaSample {
            wind_speed_ms: ws,
            wind_direction_deg: wd,
            yaw_offset_deg: yaw,
        });
        (
            c.yaw_offset_deg,
            format!("{:?}", c.status).to_lowercase(),
            c.action,
        )
    }
}

fn activation(name: &str) -> PyResult<Activation> {
    match name {
        "identity" | "linear" => Ok(Activation::Identity),
        "relu" => Ok(Activation::Relu),
        "tanh" => Ok(Activation::Tanh),
        _ => Err(value_err(format!(
            "activation {name:?}: expected relu, tanh or identity"
        ))),
    }
}

/// One layer as Python hands it over: weights (flat, row-major), their shape (rows, cols),
/// bias, activation name.
type PyLayer = (Vec<f32>, (usize, usize), Vec<f32>, String);

/// Write a blob from weights: `actors` is a list of (turbine, layers), each layer a tuple
/// (weights flat row-major, their shape, bias, activation name) with the shape (outputs,
/// inputs) as `torch.nn.Linear` stores it, checked against the layer before (the first takes
/// the observation's 6 inputs) and the bias; every weight finite. The header (controller
/// settings, observation scaling) comes from `config` as the trainer writes it, provenance
/// `Source::External` (trained outside wakesteer).
#[pyfunction]
#[pyo3(signature = (actors, config=None, overrides=None, seed=0, train_steps=0))]
fn export_blob<'py>(
    py: Python<'py>,
    actors: Vec<(u8, Vec<PyLayer>)>,
    config: Option<&str>,
    overrides: Option<&Bound<'_, PyDict>>,
    seed: u64,
    train_steps: u64,
) -> PyResult<Bound<'py, PyBytes>> {
    let cfg = load_config(config, overrides)?;
    let mut specs = Vec::new();
    for (turbine, layers) in actors {
        let mut inputs = OBS_DIM;
        let mut out = Vec::new();
        for (k, (w, (rows, cols), b, act)) in layers.into_iter().enumerate() {
            let at = format!("turbine {turbine}, layer {k}");
            if rows * cols != w.len() {
                return Err(value_err(format!(
                    "{at}: {} weights do not make a {rows} x {cols} matrix",
                    w.len()
                )));
            }
            if cols != inputs || rows != b.len() || b.is_empty() {
                let hint = if rows == inputs && cols == b.len() {
                    " (this is the transpose: weights stored (in, out), as Keras and JAX/flax \
                     store them, need layout=\"in_out\")"
                } else {
                    ""
                };
                return Err(value_err(format!(
                    "{at}: weights of shape ({rows}, {cols}) and {} biases; expected (out, in) = \
                     ({}, {inputs}) for a {inputs} -> {} layer{hint}",
                    b.len(),
                    b.len(),
                    b.len()
                )));
            }
            if let Some(i) = w.iter().chain(&b).position(|x| !x.is_finite()) {
                return Err(value_err(format!(
                    "{at}: parameter {i} is not finite (weights, then biases)"
                )));
            }
            out.push(LayerSpec {
                inputs,
                outputs: rows,
                activation: activation(&act)?,
                weights: w,
                bias: b,
            });
            inputs = rows;
        }
        specs.push(ActorSpec {
            turbine,
            layers: out,
        });
    }
    let provenance = Provenance {
        source: wakesteer_export::Source::External,
        config_hash: 0,
        seed,
        train_steps,
        delta_max_pct: cfg.env.delta_max.pct().map(|d| d as f32),
    };
    let blob = build_blob(&PolicySpec {
        header: header_for(&cfg.env, provenance),
        actors: specs,
    })
    .map_err(value_err)?;
    Ok(PyBytes::new(py, &blob))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VectorEnv>()?;
    m.add_class::<Policy>()?;
    m.add_class::<Controller>()?;
    m.add_function(wrap_pyfunction!(export_blob, m)?)?;
    m.add_function(wrap_pyfunction!(box_plan, m)?)?;
    m.add("OBS_DIM", OBS_DIM)?;
    Ok(())
}
