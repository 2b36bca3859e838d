//! The multi-agent wake-steering environment (WindGym semantics, the paper's settings): one
//! agent per turbine; every control interval each agent's action sets its turbine's yaw,
//! the agents' farm and a greedy baseline farm (all yaw 0) on the same turbulence box are
//! stepped in lock-step, and all agents share one reward (`reward.rs`).
//!
//! Episodes start from developed flow ([`FarmEnv::developed`]): wakes through the farm and a
//! whole 10-minute DEL window of developed flow before the first action, so Delta starts at
//! 0 instead of carrying the wake-arrival transient.
//!
//! Observations go through the runtime's own `ObservationWindows` and scaling, with the
//! header that `trainer export` writes into the blob, so the policy sees in training exactly
//! what it sees on the turbine.

use crate::baseline_replay::{BaselineMode, BaselineStep, BaselineTrack};
use crate::config::{DelEstimator, EnvConfig};
use crate::reward::{reward, Reward};
use std::sync::Arc;
use wakesteer_export::runtime::blob::BlobHeader;
use wakesteer_export::runtime::observation::wrap_180;
use wakesteer_export::runtime::{ObservationWindows, YawDeadBand, OBS_DIM};
use wakesteer_export::{paper_header, Provenance};
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::loads::FarmLoads;
use wakesteer_sim::validate::InvalidInput;
use wakesteer_sim::{BoxGrid, Farm, FarmConfig, FarmModels, FarmSpec, TurbulenceBox};

/// The blob header (controller settings and observation scaling) for an environment config.
pub fn header_for(cfg: &EnvConfig, provenance: Provenance) -> BlobHeader {
    let mut h = paper_header(cfg.n_turbines as u8, cfg.window_len as u16, provenance);
    h.control_interval_s = cfg.control_interval_s as f32;
    h.yaw_min_deg = -cfg.yaw_limit_deg as f32;
    h.yaw_max_deg = cfg.yaw_limit_deg as f32;
    h.yaw_rate_deg_s = cfg.yaw_rate_deg_s as f32;
    h.action_mode = cfg.action_mode as u8;
    h.yaw_deadband_deg = cfg.effective_yaw_deadband_deg() as f32;
    h.obs_ranges[4] = wakesteer_export::ObsRange {
        lo: -cfg.yaw_limit_deg as f32,
        hi: cfg.yaw_limit_deg as f32,
    };
    h.obs_ranges[5] = h.obs_ranges[4];
    h
}

/// The yaw setpoint (deg) an action gives: the runtime's mapping
/// ([`BlobHeader::yaw_target_deg`], in f32 as on the turbine) of the action clamped to
/// [-1, 1] (a non-finite action counts as 0), from the current setpoint `current_deg`.
pub fn setpoint_for(header: &BlobHeader, a: f32, current_deg: f64) -> f64 {
    let a = if a.is_finite() {
        a.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    header.yaw_target_deg(a, current_deg as f32) as f64
}

/// The farm of an environment config: the one [`FarmSpec`] that the `sim run` flags and the
/// Python keyword arguments also become.
pub fn farm_spec(cfg: &EnvConfig) -> FarmSpec {
    FarmSpec {
        layout: cfg.layout.clone(),
        n_turbines: cfg.n_turbines,
        spacing_d: cfg.spacing_d,
        wd_deg: cfg.wd_deg,
        ws_ms: cfg.ws_ms,
        ti: cfg.ti,
        dt_s: cfg.sim_dt_s,
        yaw_rate_deg_s: cfg.yaw_rate_deg_s,
        yaw_limit_deg: cfg.yaw_limit_deg,
        wake: cfg.wake,
        box_grid: BoxGrid {
            nx: cfg.box_grid[0],
            ny: cfg.box_grid[1],
            nz: cfg.box_grid[2],
            dx: cfg.box_spacing_m[0],
            dy: cfg.box_spacing_m[1],
            dz: cfg.box_spacing_m[2],
        },
    }
}

/// The simulator's config of the environment's farm; an unreadable `env.layout` is an error.
pub fn farm_config(cfg: &EnvConfig) -> Result<FarmConfig, InvalidInput> {
    farm_spec(cfg).farm_config("env.layout")
}

/// DEL estimates of one estimator for both farms at one control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DelPair {
    /// Per turbine, agents' farm, kNm.
    pub agent: Vec<f64>,
    /// Per turbine, baseline farm, kNm.
    pub baseline: Vec<f64>,
    /// Max-to-max increase, percent points.
    pub delta_pct: f64,
}

impl DelPair {
    fn new(agent: Vec<f64>, baseline: Vec<f64>) -> Self {
        let delta_pct = wakesteer_sim::loads::max_to_max_delta_pct(&agent, &baseline);
        DelPair {
            agent,
            baseline,
            delta_pct,
        }
    }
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
    /// DEL per turbine from the reward's estimator, agents' farm, kNm.
    pub del_agent: Vec<f64>,
    /// DEL per turbine from the reward's estimator, baseline farm, kNm.
    pub del_baseline: Vec<f64>,
    /// The surrogate's estimates (always computed).
    pub surrogate: DelPair,
    /// Sliding-window rainflow DELs, when the environment simulates the loads.
    pub rainflow: Option<DelPair>,
    /// The episode was cut here by the reset interval (bootstrap, not terminal).
    pub truncated: bool,
    /// Each agent turbine's yaw travel over the interval, deg (|yaw at the end - yaw at the
    /// start|: within one interval the drive moves one way at most).
    pub yaw_travel_deg: Vec<f64>,
}

/// Why a control step could not give a reward.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum EnvError {
    /// A DEL estimate was NaN or infinite (a broken surrogate file or a diverged flow): a
    /// silent zero penalty would teach the agents that anything goes.
    NonFiniteDel {
        /// "surrogate" or "rainflow".
        estimator: &'static str,
        /// "agents" or "baseline".
        farm: &'static str,
        /// Turbine.
        turbine: usize,
        /// The value.
        value: f64,
    },
    /// The actions were not one finite value per agent (`actions.rs`: the rules the Python
    /// package enforces too).
    Action(crate::actions::ActionError),
    /// The baseline farm of this episode is a replay (`baseline_replay.rs`) that has no
    /// step left: the episode ran past the recorded one, or was reset while replaying.
    BaselineReplayEnded {
        /// Control steps the record holds.
        recorded_steps: usize,
    },
}

impl std::fmt::Display for EnvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EnvError::NonFiniteDel {
                estimator,
                farm,
                turbine,
                value,
            } => write!(
                f,
                "non-finite DEL from the {estimator} for turbine {turbine} of the {farm} farm ({value}); \
                 check the surrogate file (sim surrogate-check) and the inflow"
            ),
            EnvError::Action(e) => write!(f, "{e}"),
            EnvError::BaselineReplayEnded { recorded_steps } => write!(
                f,
                "the replayed baseline farm has no step left (its record holds {recorded_steps} \
                 control steps): start a new episode from the episode source"
            ),
        }
    }
}

impl std::error::Error for EnvError {}

fn check_finite(v: &[f64], estimator: &'static str, farm: &'static str) -> Result<(), EnvError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(turbine) => Err(EnvError::NonFiniteDel {
            estimator,
            farm,
            turbine,
            value: v[turbine],
        }),
    }
}

/// The simulated flapwise loads of both farms (the rainflow estimator).
#[derive(Clone)]
struct LoadPair {
    agent: FarmLoads,
    baseline: FarmLoads,
}

/// One environment: agents' farm + baseline farm on one box. `Clone` copies the flow state
/// (the box and models are shared): the trainer caches a developed environment per box.
#[derive(Clone)]
pub struct FarmEnv {
    cfg: EnvConfig,
    header: BlobHeader,
    agents: Farm,
    baseline: Farm,
    windows: Vec<ObservationWindows>,
    surrogate: Arc<DelSurrogate>,
    loads: Option<Box<LoadPair>>,
    steps_since_reset: usize,
    spin_up_steps: usize,
    last_obs: Vec<[f32; OBS_DIM]>,
    /// The runtime's yaw dead band per agent turbine (`header.yaw_deadband_deg`), so the
    /// actions move the yaw as the turbine's controller would.
    deadbands: Vec<YawDeadBand>,
    /// Simulated, recorded or replayed baseline farm (`baseline_replay.rs`).
    baseline_mode: BaselineMode,
    /// The pool box this episode runs on, when an episode source drew it.
    pool_box: Option<usize>,
}

impl FarmEnv {
    /// An environment on fresh farms (t = 0, no wakes yet) on `turb`; the rainflow loads are
    /// simulated when the config's estimator is `rainflow`; an unreadable `env.layout` is an
    /// error. Training and evaluation use [`FarmEnv::developed`].
    pub fn new(
        cfg: &EnvConfig,
        turb: Arc<TurbulenceBox>,
        models: Arc<FarmModels>,
        surrogate: Arc<DelSurrogate>,
    ) -> Result<Self, InvalidInput> {
        Self::with_loads(
            cfg,
            turb,
            models,
            surrogate,
            cfg.del_estimator == DelEstimator::Rainflow,
        )
    }

    /// As [`FarmEnv::new`], simulating the blade loads of both farms if `loads` (evaluation
    /// reports the rainflow DEL whatever the reward uses).
    pub fn with_loads(
        cfg: &EnvConfig,
        turb: Arc<TurbulenceBox>,
        models: Arc<FarmModels>,
        surrogate: Arc<DelSurrogate>,
        loads: bool,
    ) -> Result<Self, InvalidInput> {
        let fc = farm_config(cfg)?;
        let header = header_for(
            cfg,
            Provenance {
                source: wakesteer_export::Source::Trained,
                config_hash: 0,
                seed: 0,
                train_steps: 0,
                delta_max_pct: None,
            },
        );
        let n = cfg.n_turbines;
        let new_loads = || FarmLoads::new(n, fc.sensor_window_s, fc.dt_s);
        Ok(FarmEnv {
            loads: loads.then(|| {
                Box::new(LoadPair {
                    agent: new_loads(),
                    baseline: new_loads(),
                })
            }),
            agents: Farm::new(fc.clone(), turb.clone(), models.clone()),
            baseline: Farm::new(fc, turb, models),
            windows: (0..n)
                .map(|_| ObservationWindows::new(cfg.window_len))
                .collect(),
            cfg: cfg.clone(),
            header,
            surrogate,
            steps_since_reset: 0,
            spin_up_steps: 0,
            last_obs: vec![[0.0; OBS_DIM]; n],
            deadbands: vec![YawDeadBand::default(); n],
            baseline_mode: BaselineMode::Simulate,
            pool_box: None,
        })
    }

    /// The developed-flow protocol (`docs/trainer.md`): both farms spun up at zero yaw until
    /// the wakes have passed the last rotor and one more 10-minute window has gone by (loads
    /// recorded from the wakes' arrival), so no DEL window holds the wake-arrival transient.
    /// Both farms are identical then; the baseline is a copy of the spun-up agents' farm.
    pub fn developed(
        cfg: &EnvConfig,
        turb: Arc<TurbulenceBox>,
        models: Arc<FarmModels>,
        surrogate: Arc<DelSurrogate>,
        loads: bool,
    ) -> Result<Self, InvalidInput> {
        let mut env = Self::with_loads(cfg, turb, models, surrogate, loads)?;
        let mut rec = env.loads.as_ref().map(|l| l.agent.clone());
        env.spin_up_steps = env.agents.spin_up(|f, arrived| {
            if let (Some(r), true) = (rec.as_mut(), arrived) {
                r.record(f);
            }
        });
        env.baseline = env.agents.clone();
        if let (Some(l), Some(r)) = (env.loads.as_mut(), rec) {
            l.baseline = r.clone();
            l.agent = r;
        }
        Ok(env)
    }

    /// Flow steps (`sim_dt_s`) the developed-flow spin-up took.
    pub fn spin_up_steps(&self) -> usize {
        self.spin_up_steps
    }

    /// True if the environment simulates the blade loads (rainflow DEL).
    pub fn has_loads(&self) -> bool {
        self.loads.is_some()
    }

    /// Samples in each turbine's rainflow window, agents' and baseline farm (None without
    /// loads).
    pub fn load_window_samples(&self) -> Option<(Vec<usize>, Vec<usize>)> {
        self.loads.as_ref().map(|l| {
            (
                l.agent.windows().iter().map(|w| w.len()).collect(),
                l.baseline.windows().iter().map(|w| w.len()).collect(),
            )
        })
    }

    /// The agents' farm (for evaluation output).
    pub fn agents_farm(&self) -> &Farm {
        &self.agents
    }

    /// The baseline farm. While its episode replays the baseline
    /// ([`FarmEnv::replays_baseline`]) this is the farm at the episode's start.
    pub fn baseline_farm(&self) -> &Farm {
        &self.baseline
    }

    /// The pool box the episode source drew this episode on (None for an environment made
    /// directly).
    pub fn pool_box(&self) -> Option<usize> {
        self.pool_box
    }

    pub(crate) fn set_pool_box(&mut self, k: usize) {
        self.pool_box = Some(k);
    }

    /// True while the baseline farm is read from a recorded episode instead of simulated.
    pub fn replays_baseline(&self) -> bool {
        self.baseline_mode.skips_the_farm()
    }

    /// From now on, keep what the baseline farm gives at each control step (call at the
    /// episode's start: the record is the episode's from its first step).
    pub(crate) fn record_baseline(&mut self) {
        self.baseline_mode = BaselineMode::Record(BaselineTrack::default());
    }

    /// From now on, read the baseline farm from `track`, recorded on the same box from the
    /// same start (call at the episode's start).
    pub(crate) fn replay_baseline(&mut self, track: Arc<BaselineTrack>) {
        self.baseline_mode = BaselineMode::Replay { track, next: 0 };
    }

    /// The recorded baseline, if this episode recorded one (it stops recording).
    pub(crate) fn take_baseline_record(&mut self) -> Option<BaselineTrack> {
        match std::mem::take(&mut self.baseline_mode) {
            BaselineMode::Record(track) => Some(track),
            other => {
                self.baseline_mode = other;
                None
            }
        }
    }

    /// The replayed step the next control interval reads (None when simulating or
    /// recording; an error when the replay has ended).
    fn replayed_step(&self) -> Result<Option<&BaselineStep>, EnvError> {
        match &self.baseline_mode {
            BaselineMode::Replay { track, next } => {
                track
                    .steps
                    .get(*next)
                    .map(Some)
                    .ok_or(EnvError::BaselineReplayEnded {
                        recorded_steps: track.steps.len(),
                    })
            }
            BaselineMode::Ended => Err(EnvError::BaselineReplayEnded { recorded_steps: 0 }),
            _ => Ok(None),
        }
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

    /// The latest observation per agent (the one `reset` or the last `step` returned).
    pub fn observation(&self) -> Vec<[f32; OBS_DIM]> {
        self.last_obs.clone()
    }

    fn observe(&mut self) -> Vec<[f32; OBS_DIM]> {
        self.last_obs = self.observe_now();
        self.last_obs.clone()
    }

    fn observe_now(&mut self) -> Vec<[f32; OBS_DIM]> {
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

    /// Advance both farms (and their loads) by one control interval; returns the mean farm
    /// powers over it, kW (the baseline's 0 when it is replayed: the record has it).
    fn advance(&mut self) -> (f64, f64) {
        let sub = (self.cfg.control_interval_s / self.cfg.sim_dt_s).round() as usize;
        let baseline = !self.baseline_mode.skips_the_farm();
        let (mut pa, mut pb) = (0.0, 0.0);
        for _ in 0..sub {
            self.agents.step();
            if baseline {
                self.baseline.step();
            }
            if let Some(l) = self.loads.as_mut() {
                l.agent.record(&self.agents);
                if baseline {
                    l.baseline.record(&self.baseline);
                }
            }
            pa += self.agents.farm_power_kw() / sub as f64;
            if baseline {
                pb += self.baseline.farm_power_kw() / sub as f64;
            }
        }
        (pa, pb)
    }

    /// Reset to zero yaw (the flow goes on), empty the observation windows; returns the first
    /// observation after `warmup_steps` control intervals at zero yaw.
    pub fn reset(&mut self) -> Vec<[f32; OBS_DIM]> {
        // A replay follows its record from the episode's start; after a reset it cannot.
        if self.baseline_mode.skips_the_farm() {
            self.baseline_mode = BaselineMode::Ended;
        }
        let zero = vec![0.0; self.cfg.n_turbines];
        self.agents.reset_yaw_to(&zero);
        self.baseline.reset_yaw_to(&zero);
        for w in &mut self.windows {
            w.clear();
        }
        for d in &mut self.deadbands {
            d.reset();
        }
        self.steps_since_reset = 0;
        for _ in 0..self.cfg.warmup_steps.saturating_sub(1) {
            self.advance();
            self.observe();
        }
        self.observe()
    }

    /// Map an action in [-1, 1] to a yaw setpoint for turbine `i`: [`setpoint_for`] with
    /// this environment's blob header and the turbine's current setpoint.
    fn setpoint(&self, i: usize, a: f32) -> f64 {
        setpoint_for(
            &self.header,
            a,
            self.agents.turbines()[i].actuator.setpoint_deg,
        )
    }

    /// One control interval with one action per agent. With a yaw dead band (header
    /// `yaw_deadband_deg` > 0) each turbine's setpoint goes through the runtime's
    /// [`YawDeadBand`] from the yaw the drive is at, exactly as the controller decides on the
    /// turbine; with none, the setpoint is the action's target, as before.
    pub fn step(&mut self, actions: &[f32]) -> Result<StepResult, EnvError> {
        crate::actions::check_actions(actions, self.cfg.n_turbines).map_err(EnvError::Action)?;
        let band = self.header.yaw_deadband_deg;
        let setpoints: Vec<f64> = (0..self.cfg.n_turbines)
            .map(|i| {
                let target = self.setpoint(i, actions.get(i).copied().unwrap_or(0.0));
                if band > 0.0 {
                    let now = self.agents.turbines()[i].actuator.yaw_deg as f32;
                    self.deadbands[i].target(target as f32, now, band) as f64
                } else {
                    target
                }
            })
            .collect();
        let result = self.step_setpoints(&setpoints)?;
        if band > 0.0 {
            for (i, d) in self.deadbands.iter_mut().enumerate() {
                let reached = self.agents.turbines()[i].actuator.yaw_deg as f32;
                d.reached(reached, setpoints[i] as f32);
            }
        }
        Ok(result)
    }

    /// One control interval with yaw-offset setpoints (deg) for the agents' farm (evaluation
    /// through the runtime, which produces setpoints itself).
    pub fn step_setpoints(&mut self, setpoints: &[f64]) -> Result<StepResult, EnvError> {
        let yaw_before: Vec<f64> = self
            .agents
            .turbines()
            .iter()
            .map(|t| t.actuator.yaw_deg)
            .collect();
        // A replay with no step left is an error before anything moves.
        self.replayed_step()?;
        self.agents.set_yaw_setpoints(setpoints);
        let (pa, pb) = self.advance();
        let yaw_travel_deg = self
            .agents
            .turbines()
            .iter()
            .zip(&yaw_before)
            .map(|(t, y0)| (t.actuator.yaw_deg - y0).abs())
            .collect();
        let replayed = self.replayed_step()?.cloned();
        let pb = replayed.as_ref().map_or(pb, |r| r.power_kw);
        let baseline_surrogate = match &replayed {
            Some(r) => r.surrogate_del_knm.clone(),
            None => self.baseline.del_estimates(&self.surrogate),
        };
        let surrogate = DelPair::new(
            self.agents.del_estimates(&self.surrogate),
            baseline_surrogate,
        );
        check_finite(&surrogate.agent, "surrogate", "agents")?;
        check_finite(&surrogate.baseline, "surrogate", "baseline")?;
        let rainflow = match self.loads.as_mut() {
            Some(l) => {
                let baseline = match &replayed {
                    // A record without the loads cannot stand in for them.
                    Some(r) => r
                        .rainflow_del_knm
                        .clone()
                        .ok_or(EnvError::BaselineReplayEnded { recorded_steps: 0 })?,
                    None => l.baseline.dels(),
                };
                let p = DelPair::new(l.agent.dels(), baseline);
                check_finite(&p.agent, "rainflow", "agents")?;
                check_finite(&p.baseline, "rainflow", "baseline")?;
                Some(p)
            }
            None => None,
        };
        match &mut self.baseline_mode {
            BaselineMode::Record(track) => track.steps.push(BaselineStep {
                power_kw: pb,
                surrogate_del_knm: surrogate.baseline.clone(),
                rainflow_del_knm: rainflow.as_ref().map(|r| r.baseline.clone()),
            }),
            BaselineMode::Replay { next, .. } => *next += 1,
            _ => {}
        }
        let used = match (self.cfg.del_estimator, &rainflow) {
            (DelEstimator::Rainflow, Some(r)) => r,
            _ => &surrogate,
        };
        let r = reward(
            pa,
            pb,
            &used.agent,
            &used.baseline,
            self.cfg.delta_max.pct(),
        );
        let (del_agent, del_baseline) = (used.agent.clone(), used.baseline.clone());
        self.steps_since_reset += 1;
        let truncated = self.steps_since_reset >= self.cfg.reset_interval;
        Ok(StepResult {
            obs: self.observe(),
            reward: r,
            power_agent_kw: pa,
            power_baseline_kw: pb,
            del_agent,
            del_baseline,
            surrogate,
            rainflow,
            truncated,
            yaw_travel_deg,
        })
    }
}
