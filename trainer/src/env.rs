//! The multi-agent wake-steering environment (WindGym semantics, the paper's settings): one
//! agent per turbine; every control interval each agent's action sets its turbine's yaw,
//! the agents' farm and a greedy baseline farm (all yaw 0) on the same turbulence box are
//! stepped in lock-step, and all agents share one reward (`reward.rs`).
//!
//! Observations go through the runtime's own `ObservationWindows` and scaling, with the
//! header that `trainer export` writes into the blob, so the policy sees in training exactly
//! what it sees on the turbine.

use crate::config::{ActionMode, EnvConfig};
use crate::reward::{reward, Reward};
use std::sync::Arc;
use wakesteer_export::runtime::blob::BlobHeader;
use wakesteer_export::runtime::observation::wrap_180;
use wakesteer_export::runtime::{ObservationWindows, OBS_DIM};
use wakesteer_export::{paper_header, Provenance};
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::{Farm, FarmConfig, FarmModels, TurbulenceBox};

/// The blob header (controller settings and observation scaling) for an environment config.
pub fn header_for(cfg: &EnvConfig, provenance: Provenance) -> BlobHeader {
    let mut h = paper_header(cfg.n_turbines as u8, cfg.window_len as u16, provenance);
    h.control_interval_s = cfg.control_interval_s as f32;
    h.yaw_min_deg = -cfg.yaw_limit_deg as f32;
    h.yaw_max_deg = cfg.yaw_limit_deg as f32;
    h.yaw_rate_deg_s = cfg.yaw_rate_deg_s as f32;
    h.action_mode = match cfg.action_mode {
        ActionMode::Setpoint => wakesteer_export::ActionMode::Setpoint as u8,
        ActionMode::YawChange => wakesteer_export::ActionMode::YawChange as u8,
    };
    h.obs_ranges[4] = wakesteer_export::ObsRange {
        lo: -cfg.yaw_limit_deg as f32,
        hi: cfg.yaw_limit_deg as f32,
    };
    h.obs_ranges[5] = h.obs_ranges[4];
    h
}

/// The farm config of the environment.
pub fn farm_config(cfg: &EnvConfig) -> FarmConfig {
    let mut f = FarmConfig::paper(cfg.spacing_d);
    f.turbines_xy_m = (0..cfg.n_turbines)
        .map(|i| (i as f64 * cfg.spacing_d * 93.0, 0.0))
        .collect();
    f.ws_ms = cfg.ws_ms;
    f.ti = cfg.ti;
    f.dt_s = cfg.sim_dt_s;
    f.yaw_rate_deg_s = cfg.yaw_rate_deg_s;
    f.yaw_limit_deg = cfg.yaw_limit_deg;
    f
}

/// What one control step returns.
#[derive(Clone, Debug)]
pub struct StepResult {
    /// Next observation per agent.
    pub obs: Vec<[f32; OBS_DIM]>,
    /// Shared reward.
    pub reward: Reward,
    /// Mean farm power over the interval, agents' farm, kW.
    pub power_agent_kw: f64,
    /// Mean farm power over the interval, baseline farm, kW.
    pub power_baseline_kw: f64,
    /// DEL estimate per turbine, agents' farm, kNm.
    pub del_agent: Vec<f64>,
    /// DEL estimate per turbine, baseline farm, kNm.
    pub del_baseline: Vec<f64>,
    /// The episode was cut here by the reset interval (bootstrap, not terminal).
    pub truncated: bool,
}

/// One environment: agents' farm + baseline farm on one box.
pub struct FarmEnv {
    cfg: EnvConfig,
    header: BlobHeader,
    agents: Farm,
    baseline: Farm,
    windows: Vec<ObservationWindows>,
    surrogate: Arc<DelSurrogate>,
    steps_since_reset: usize,
}

impl FarmEnv {
    /// An environment on `turb` (shared with nothing else being written).
    pub fn new(
        cfg: &EnvConfig,
        turb: Arc<TurbulenceBox>,
        models: Arc<FarmModels>,
        surrogate: Arc<DelSurrogate>,
    ) -> Self {
        let fc = farm_config(cfg);
        let header = header_for(
            cfg,
            Provenance {
                source: 1,
                config_hash: 0,
                seed: 0,
                train_steps: 0,
                delta_max_pct: None,
            },
        );
        FarmEnv {
            agents: Farm::new(fc.clone(), turb.clone(), models.clone()),
            baseline: Farm::new(fc, turb, models),
            windows: (0..cfg.n_turbines)
                .map(|_| ObservationWindows::new(cfg.window_len))
                .collect(),
            cfg: cfg.clone(),
            header,
            surrogate,
            steps_since_reset: 0,
        }
    }

    /// The agents' farm (for evaluation output).
    pub fn agents_farm(&self) -> &Farm {
        &self.agents
    }

    /// The baseline farm.
    pub fn baseline_farm(&self) -> &Farm {
        &self.baseline
    }

    /// Global wind speed and direction: means over the turbines' nacelle sensors (the
    /// direction wrap-safe about the first turbine's).
    pub fn global_wind(farm: &Farm) -> (f64, f64) {
        let t = farm.turbines();
        let ws = t.iter().map(|x| x.nacelle_ws_ms).sum::<f64>() / t.len() as f64;
        let r = t[0].nacelle_wd_deg;
        let d = t
            .iter()
            .map(|x| wrap_180((x.nacelle_wd_deg - r) as f32) as f64)
            .sum::<f64>()
            / t.len() as f64;
        (ws, (r + d).rem_euclid(360.0))
    }

    fn observe(&mut self) -> Vec<[f32; OBS_DIM]> {
        let (ws, wd) = Self::global_wind(&self.agents);
        let yaws: Vec<f64> = self
            .agents
            .turbines()
            .iter()
            .map(|t| t.actuator.yaw_deg)
            .collect();
        self.windows
            .iter_mut()
            .zip(yaws)
            .map(|(w, yaw)| {
                let raw = w.push(ws as f32, wd as f32, yaw as f32);
                ObservationWindows::scale(&raw, &self.header.obs_ranges)
            })
            .collect()
    }

    /// Reset to zero yaw (the flow goes on), empty the observation windows; returns the first
    /// observation after `warmup_steps` control intervals at zero yaw.
    pub fn reset(&mut self) -> Vec<[f32; OBS_DIM]> {
        let zero = vec![0.0; self.cfg.n_turbines];
        self.agents.reset_yaw_to(&zero);
        self.baseline.reset_yaw_to(&zero);
        for w in &mut self.windows {
            w.clear();
        }
        self.steps_since_reset = 0;
        let sub = (self.cfg.control_interval_s / self.cfg.sim_dt_s).round() as usize;
        for _ in 0..self.cfg.warmup_steps.saturating_sub(1) {
            for _ in 0..sub {
                self.agents.step();
                self.baseline.step();
            }
            self.observe();
        }
        self.observe()
    }

    /// Map an action in [-1, 1] to a yaw setpoint for turbine `i`.
    fn setpoint(&self, i: usize, a: f32) -> f64 {
        let a = if a.is_finite() {
            a.clamp(-1.0, 1.0) as f64
        } else {
            0.0
        };
        match self.cfg.action_mode {
            ActionMode::Setpoint => a * self.cfg.yaw_limit_deg,
            ActionMode::YawChange => {
                self.agents.turbines()[i].actuator.setpoint_deg
                    + a * self.cfg.yaw_rate_deg_s * self.cfg.control_interval_s
            }
        }
    }

    /// One control interval with one action per agent.
    pub fn step(&mut self, actions: &[f32]) -> StepResult {
        let setpoints: Vec<f64> = (0..self.cfg.n_turbines)
            .map(|i| self.setpoint(i, actions.get(i).copied().unwrap_or(0.0)))
            .collect();
        self.step_setpoints(&setpoints)
    }

    /// One control interval with yaw-offset setpoints (deg) for the agents' farm (evaluation
    /// through the runtime, which produces setpoints itself).
    pub fn step_setpoints(&mut self, setpoints: &[f64]) -> StepResult {
        self.agents.set_yaw_setpoints(setpoints);
        let sub = (self.cfg.control_interval_s / self.cfg.sim_dt_s).round() as usize;
        let (mut pa, mut pb) = (0.0, 0.0);
        for _ in 0..sub {
            self.agents.step();
            self.baseline.step();
            pa += self.agents.farm_power_kw() / sub as f64;
            pb += self.baseline.farm_power_kw() / sub as f64;
        }
        let del_agent = self.agents.del_estimates(&self.surrogate);
        let del_baseline = self.baseline.del_estimates(&self.surrogate);
        let r = reward(pa, pb, &del_agent, &del_baseline, self.cfg.delta_max.pct());
        self.steps_since_reset += 1;
        let truncated = self.steps_since_reset >= self.cfg.reset_interval;
        StepResult {
            obs: self.observe(),
            reward: r,
            power_agent_kw: pa,
            power_baseline_kw: pb,
            del_agent,
            del_baseline,
            truncated,
        }
    }
}
