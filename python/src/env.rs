//! `Env`: one multi-agent farm environment (agents' farm and greedy baseline in lock-step),
//! its observations as f32 bytes and its step info.

use crate::*;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};
use wakesteer_env::actions::{check_actions, check_box, check_step, ActionError};
use wakesteer_env::config::Config;
use wakesteer_env::env::{FarmEnv, StepResult};
use wakesteer_env::episodes::Episodes;
use wakesteer_export::runtime::OBS_DIM;

pub(crate) fn obs_bytes<'py>(py: Python<'py>, obs: &[[f32; OBS_DIM]]) -> Bound<'py, PyByteArray> {
    let mut b = Vec::with_capacity(obs.len() * OBS_DIM * 4);
    for v in obs.iter().flatten() {
        b.extend_from_slice(&v.to_le_bytes());
    }
    PyByteArray::new(py, &b)
}

/// Python's actions (f64) as the environment's: finite values clamped to [-1, 1] (in f64,
/// so 1e300 is 1, not inf), then the trainer's rules (one per agent, all finite).
pub(crate) fn prepare_actions(actions: &[f64], n_agents: usize) -> Result<Vec<f32>, ActionError> {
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

pub(crate) fn info<'py>(
    py: Python<'py>,
    env: &FarmEnv,
    r: &StepResult,
) -> PyResult<Bound<'py, PyDict>> {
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
pub(crate) struct Env {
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
