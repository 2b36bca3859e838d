//! `wakesteer._native`: the Rust side of the Python package. It wraps the trainer's
//! environment (the same `Episodes` and `FarmEnv` the trainer steps, so the same seed gives
//! the same bits), the runtime's `Controller`, and blob export; the Python modules
//! `wakesteer.env` and `wakesteer.gym` turn these into PettingZoo and Gymnasium
//! environments. No libtorch: the trainer is built without its `torch` feature.
//!
//! Observations cross as little-endian f32 bytes (`numpy.frombuffer` reads them without a
//! further copy); stepping releases the GIL, and `VectorEnv` steps its environments on
//! threads.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use wakesteer_export::runtime::{Activation, OBS_DIM};
use wakesteer_export::{build_blob, ActorSpec, AlignedBytes, LayerSpec, PolicySpec, Provenance};
use wakesteer_trainer::config::Config;
use wakesteer_trainer::env::{header_for, FarmEnv, StepResult};
use wakesteer_trainer::episodes::Episodes;

fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn runtime_err(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A Python value as TOML.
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
    Err(value_err(format!("cannot use {v} in a config")))
}

/// The config file (or the defaults) with `overrides` applied: keys `section.key`, or a bare
/// key of `env`, `sac` or `train` (searched in that order); unknown keys are refused by the
/// config's own parser.
fn load_config(path: Option<&str>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Config> {
    let text = match path {
        Some(p) => std::fs::read_to_string(p).map_err(|e| value_err(format!("{p}: {e}")))?,
        None => String::new(),
    };
    let mut table: toml::Table = toml::from_str(&text).map_err(value_err)?;
    if let Some(o) = overrides {
        let defaults = toml::Table::try_from(Config::default()).map_err(runtime_err)?;
        for (k, v) in o.iter() {
            let key: String = k.extract()?;
            let (section, name) = match key.split_once('.') {
                Some((s, n)) => (s.to_string(), n.to_string()),
                None => {
                    let s = ["env", "sac", "train"]
                        .into_iter()
                        .find(|s| {
                            defaults
                                .get(*s)
                                .and_then(|t| t.as_table())
                                .is_some_and(|t| t.contains_key(&key))
                        })
                        .ok_or_else(|| value_err(format!("unknown config key {key:?}")))?;
                    (s.to_string(), key.clone())
                }
            };
            let sec = table
                .entry(section.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            let sec = sec
                .as_table_mut()
                .ok_or_else(|| value_err(format!("{section} is not a table")))?;
            sec.insert(name, to_toml(&v)?);
        }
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
            std::fs::write(&file, SHIPPED_SURROGATE)
                .map_err(|e| runtime_err(format!("{}: {e}", file.display())))?;
        }
        cfg.env.surrogate = file.display().to_string();
    }
    Ok(cfg)
}

/// The repository's DEL surrogate, built in.
const SHIPPED_SURROGATE: &[u8] = include_bytes!("../../sim/data/del_surrogate.bin");

fn obs_bytes<'py>(py: Python<'py>, obs: &[[f32; OBS_DIM]]) -> Bound<'py, PyBytes> {
    let mut b = Vec::with_capacity(obs.len() * OBS_DIM * 4);
    for v in obs.iter().flatten() {
        b.extend_from_slice(&v.to_le_bytes());
    }
    PyBytes::new(py, &b)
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

    /// The resolved config as TOML.
    #[getter]
    fn config_toml(&self) -> PyResult<String> {
        toml::to_string(&self.cfg).map_err(runtime_err)
    }

    /// Pool box of a seeded reset.
    fn box_for_seed(&self, seed: u64) -> usize {
        self.episodes.box_for_seed(seed)
    }

    /// Start an episode on pool box `box_index` (developed flow, warm-up done); returns the
    /// observations (f32 bytes, n_agents x obs_dim).
    fn reset<'py>(&mut self, py: Python<'py>, box_index: usize) -> PyResult<Bound<'py, PyBytes>> {
        let episodes = &mut self.episodes;
        let env = py
            .allow_threads(|| episodes.episode(box_index))
            .map_err(runtime_err)?;
        let obs = obs_bytes(py, &env.observation());
        self.env = Some(env);
        Ok(obs)
    }

    /// One control interval: (observations, shared reward, truncated, info).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<f32>,
    ) -> PyResult<(Bound<'py, PyBytes>, f64, bool, Bound<'py, PyDict>)> {
        if actions.len() != self.cfg.env.n_turbines {
            return Err(value_err(format!(
                "{} actions for {} agents",
                actions.len(),
                self.cfg.env.n_turbines
            )));
        }
        let env = self
            .env
            .as_mut()
            .ok_or_else(|| runtime_err("step before reset"))?;
        let r = py
            .allow_threads(|| env.step(&actions))
            .map_err(runtime_err)?;
        let i = info(py, env, &r)?;
        Ok((obs_bytes(py, &r.obs), r.reward.r_total, r.truncated, i))
    }
}

/// `n` environments of one config stepped together on threads (GIL released); an
/// environment whose episode is truncated starts the next one on the next box drawn.
#[pyclass(module = "wakesteer._native")]
struct VectorEnv {
    cfg: Config,
    episodes: Episodes,
    envs: Vec<FarmEnv>,
    next_seed: u64,
    /// Worker threads (asked once: `available_parallelism` reads cgroup files each call).
    threads: usize,
}

#[pymethods]
impl VectorEnv {
    #[new]
    #[pyo3(signature = (n, config=None, overrides=None, seed=0))]
    fn new(
        n: usize,
        config: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
        seed: u64,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(value_err("VectorEnv needs n >= 1"));
        }
        let cfg = load_config(config, overrides)?;
        let episodes = Episodes::lazy(&cfg).map_err(value_err)?;
        let mut v = VectorEnv {
            cfg,
            episodes,
            envs: Vec::with_capacity(n),
            next_seed: seed,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        for _ in 0..n {
            let e = v.next_episode()?;
            v.envs.push(e);
        }
        Ok(v)
    }

    /// Environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Agents per environment.
    #[getter]
    fn n_agents(&self) -> usize {
        self.cfg.env.n_turbines
    }

    /// Current observations (f32 bytes, num_envs x n_agents x obs_dim).
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let all: Vec<[f32; OBS_DIM]> = self.envs.iter().flat_map(|e| e.observation()).collect();
        obs_bytes(py, &all)
    }

    /// Step every environment with its row of `actions` (num_envs x n_agents, row-major):
    /// (observations, rewards, truncated).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<f32>,
    ) -> PyResult<(Bound<'py, PyBytes>, Vec<f64>, Vec<bool>)> {
        let na = self.cfg.env.n_turbines;
        if actions.len() != na * self.envs.len() {
            return Err(value_err(format!(
                "{} actions for {} environments x {na} agents",
                actions.len(),
                self.envs.len()
            )));
        }
        let threads = self.threads;
        let envs = &mut self.envs;
        let results: Vec<Result<StepResult, String>> = py.allow_threads(|| {
            let chunk = envs.len().div_ceil(threads.max(1));
            std::thread::scope(|s| {
                let handles: Vec<_> = envs
                    .chunks_mut(chunk)
                    .zip(actions.chunks(na * chunk))
                    .map(|(es, acts)| {
                        s.spawn(move || {
                            es.iter_mut()
                                .zip(acts.chunks(na))
                                .map(|(e, a)| e.step(a).map_err(|x| x.to_string()))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| {
                        h.join()
                            .unwrap_or_else(|_| vec![Err("thread panicked".into())])
                    })
                    .collect()
            })
        });
        let mut obs = Vec::with_capacity(self.envs.len() * na);
        let (mut rewards, mut truncated) = (Vec::new(), Vec::new());
        for (i, r) in results.into_iter().enumerate() {
            let r = r.map_err(runtime_err)?;
            rewards.push(r.reward.r_total);
            truncated.push(r.truncated);
            if r.truncated {
                self.envs[i] = self.next_episode()?;
                obs.extend(self.envs[i].observation());
            } else {
                obs.extend(r.obs);
            }
        }
        Ok((obs_bytes(py, &obs), rewards, truncated))
    }
}

impl VectorEnv {
    /// The episode of the next reset seed (seeds count up from the constructor's).
    fn next_episode(&mut self) -> PyResult<FarmEnv> {
        let k = self.episodes.box_for_seed(self.next_seed);
        self.next_seed += 1;
        self.episodes.episode(k).map_err(runtime_err)
    }
}

/// A policy blob, checked by the runtime (kept in memory for the process's lifetime, as a
/// controller's flash image would be).
#[pyclass(module = "wakesteer._native")]
struct Policy {
    bytes: &'static [u8],
    policy: wakesteer_export::runtime::Policy<'static>,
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
        let aligned: &'static AlignedBytes = Box::leak(Box::new(AlignedBytes::new(bytes)));
        let bytes = aligned.as_bytes();
        let policy = wakesteer_export::runtime::Policy::from_bytes(bytes).map_err(value_err)?;
        Ok(Policy { bytes, policy })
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

    /// The blob's summary (as `trainer inspect` prints it).
    fn summary(&self) -> String {
        wakesteer_export::summary(&self.policy, self.bytes.len())
    }

    /// The runtime controller of `turbine`.
    fn controller(&self, turbine: u8) -> PyResult<Controller> {
        let c =
            wakesteer_export::runtime::Controller::new(&self.policy, turbine).map_err(value_err)?;
        Ok(Controller { inner: c })
    }
}

/// The turbine's controller: exactly the code that runs on the Cortex-M4F.
#[pyclass(module = "wakesteer._native")]
struct Controller {
    inner: wakesteer_export::runtime::Controller<'static>,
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

/// Write a blob from weights: `actors` is a list of (turbine, layers), each layer a tuple
/// (weights as a flat row-major list of outputs x inputs, bias, activation name); the header
/// (controller settings, observation scaling) comes from `config` as the trainer writes it,
/// provenance source 3 (trained outside wakesteer).
#[pyfunction]
#[pyo3(signature = (actors, config=None, overrides=None, seed=0, train_steps=0))]
fn export_blob<'py>(
    py: Python<'py>,
    actors: Vec<(u8, Vec<(Vec<f32>, Vec<f32>, String)>)>,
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
        for (k, (w, b, act)) in layers.into_iter().enumerate() {
            if b.is_empty() || w.len() != b.len() * inputs {
                return Err(value_err(format!(
                    "turbine {turbine}, layer {k}: {} weights and {} biases do not make a {} -> {} layer",
                    w.len(),
                    b.len(),
                    inputs,
                    b.len()
                )));
            }
            let outputs = b.len();
            out.push(LayerSpec {
                inputs,
                outputs,
                activation: activation(&act)?,
                weights: w,
                bias: b,
            });
            inputs = outputs;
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
    m.add("OBS_DIM", OBS_DIM)?;
    Ok(())
}
