//! Training configuration (TOML). Every section and key has the paper's value as default;
//! unknown keys are rejected by name (`deny_unknown_fields`), so a typo never silently falls
//! back to a default.

use crate::error::{Error, IoAt, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How an action in [-1, 1] becomes a yaw command: the runtime's own enum (`"setpoint"` or
/// `"yaw_change"` in the config), so the environment and the turbine share one mapping.
pub use wakesteer_export::runtime::blob::ActionMode;

/// The DEL-increase limit: a number of percent points or `"none"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DeltaMax {
    /// Percent points.
    Pct(f64),
    /// The string "none": unconstrained.
    Named(DeltaMaxName),
}

/// `"none"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaMaxName {
    /// Unconstrained.
    None,
}

impl DeltaMax {
    /// The limit in percent points, `None` if unconstrained.
    pub fn pct(&self) -> Option<f64> {
        match self {
            DeltaMax::Pct(p) => Some(*p),
            DeltaMax::Named(_) => None,
        }
    }

    /// Parse a CLI value: a number or "none" (also `str::parse`, so clap parses
    /// `--delta-max` into a `DeltaMax` directly).
    pub fn parse(s: &str) -> Result<Self> {
        if s.eq_ignore_ascii_case("none") {
            Ok(DeltaMax::Named(DeltaMaxName::None))
        } else {
            s.parse::<f64>().map(DeltaMax::Pct).map_err(|_| {
                Error::Usage(format!("--delta-max: '{s}' is neither a number nor 'none'"))
            })
        }
    }
}

impl std::str::FromStr for DeltaMax {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        DeltaMax::parse(s)
    }
}

/// Where the reward's DEL (and so Delta) comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DelEstimator {
    /// The sector-averaged neural surrogate (the paper's choice; about 1 us per turbine).
    Surrogate,
    /// 10-minute sliding-window rainflow DEL of the simulated blade-root flapwise moment of
    /// every turbine of both farms (the paper's Fig. 4a estimator, in the loop).
    Rainflow,
}

/// The environment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Turbines inline along the wind.
    pub n_turbines: usize,
    /// Spacing, rotor diameters.
    pub spacing_d: f64,
    /// Mean wind speed, m/s.
    pub ws_ms: f64,
    /// Turbulence intensity.
    pub ti: f64,
    /// Control interval, s.
    pub control_interval_s: f64,
    /// Simulator step, s.
    pub sim_dt_s: f64,
    /// Yaw range +-, deg.
    pub yaw_limit_deg: f64,
    /// Yaw rate, deg/s.
    pub yaw_rate_deg_s: f64,
    /// Action mode.
    pub action_mode: ActionMode,
    /// Sliding-mean window of the observation, control steps.
    pub window_len: usize,
    /// DEL-increase limit.
    pub delta_max: DeltaMax,
    /// DEL surrogate file.
    pub surrogate: String,
    /// Parallel environments.
    pub n_env: usize,
    /// Mann boxes in the pool.
    pub box_pool: usize,
    /// First seed of the pool.
    pub box_seed: u64,
    /// Box grid nx, ny, nz.
    pub box_grid: [usize; 3],
    /// Box spacing dx, dy, dz, m.
    pub box_spacing_m: [f64; 3],
    /// Box cache folder.
    pub box_cache: String,
    /// Reset all yaw offsets to 0 every this many control steps of each environment.
    pub reset_interval: usize,
    /// Control steps at zero yaw that fill the observation windows before an episode's first
    /// action, after the developed-flow spin-up (`docs/trainer.md`).
    pub warmup_steps: usize,
    /// The reward's DEL estimator.
    pub del_estimator: DelEstimator,
    /// Layout: `"row"` (an inline row of `n_turbines` at `spacing_d`), a preset (`"row3"`,
    /// `"lillgrund"`) or a CSV file of `x_m,y_m` in a fixed frame; its turbine count must be
    /// `n_turbines`.
    pub layout: String,
    /// Meteorological wind direction, deg (the layout is turned into the wind frame).
    pub wd_deg: f64,
    /// The wake model's parts (`[env.wake]`: deficit, deflection, superposition,
    /// added_turbulence, rotor_average; defaults: the paper's set-up).
    pub wake: wakesteer_sim::WakeModels,
    /// Yaw dead band, deg: the commanded offset only starts to move when the policy's target
    /// differs from it by more than this, then moves at the rate limit until it reaches the
    /// target (the runtime's dead band with hysteresis; written into the blob header, so the
    /// turbine does what training saw). 0: none, the paper's set-up.
    #[serde(skip_serializing_if = "is_zero")]
    pub yaw_deadband_deg: f64,
}

/// Keys added after the paper's set-up are left out of the saved config while at their
/// defaults, so a run's config hash (and its blob) stays what it was before they existed.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_zero_usize(x: &usize) -> bool {
    *x == 0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            n_turbines: 3,
            spacing_d: 6.0,
            ws_ms: 10.0,
            ti: 0.05,
            control_interval_s: 10.0,
            sim_dt_s: 1.0,
            yaw_limit_deg: 30.0,
            yaw_rate_deg_s: 0.25,
            action_mode: ActionMode::Setpoint,
            window_len: 30,
            delta_max: DeltaMax::Pct(20.0),
            surrogate: "sim/data/del_surrogate.bin".into(),
            n_env: 15,
            box_pool: 60,
            box_seed: 1,
            box_grid: [4096, 64, 64],
            box_spacing_m: [12276.0 / 4096.0, 4.0, 4.0],
            box_cache: "boxes".into(),
            reset_interval: 1000,
            warmup_steps: 30,
            del_estimator: DelEstimator::Surrogate,
            layout: "row".into(),
            wd_deg: 270.0,
            wake: wakesteer_sim::WakeModels::default(),
            yaw_deadband_deg: 0.0,
        }
    }
}

/// SAC hyper-parameters (CleanRL `sac_continuous_action` defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Hidden width of actor and critics.
    pub hidden: i64,
    /// Discount.
    pub gamma: f64,
    /// Target smoothing.
    pub tau: f64,
    /// Minibatch.
    pub batch_size: usize,
    /// Replay buffer capacity (transitions per agent).
    pub buffer_size: usize,
    /// Environment steps (summed over environments) before learning starts.
    pub learning_starts: usize,
    /// Actor learning rate.
    pub policy_lr: f64,
    /// Critic learning rate.
    pub q_lr: f64,
    /// Entropy-coefficient learning rate.
    pub alpha_lr: f64,
    /// Actor updated every this many critic updates (and then this many times).
    pub policy_frequency: usize,
    /// Target networks updated every this many critic updates.
    pub target_network_frequency: usize,
    /// Tune the entropy coefficient toward target -|A|.
    pub autotune: bool,
    /// Entropy coefficient when not tuned (CleanRL 0.2).
    pub alpha: f64,
    /// Start value of the tuned entropy coefficient (CleanRL: 1, i.e. log alpha = 0).
    pub alpha_init: f64,
}

impl Default for SacConfig {
    fn default() -> Self {
        SacConfig {
            hidden: 256,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 1_000_000,
            learning_starts: 5000,
            policy_lr: 3e-4,
            q_lr: 1e-3,
            alpha_lr: 1e-3,
            policy_frequency: 2,
            target_network_frequency: 1,
            autotune: true,
            alpha: 0.2,
            alpha_init: 1.0,
        }
    }
}

/// Run length and bookkeeping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Cumulative environment steps (summed over the parallel environments).
    pub total_steps: usize,
    /// Seed.
    pub seed: u64,
    /// Intra-op threads of libtorch (the batched updates' matrix products). A speed setting
    /// only: 1 and 2 give the same bits (`trainer/tests/sac.rs`).
    pub torch_threads: i32,
    /// Worker threads for stepping the environments and for the agents' updates (one
    /// learner per thread at a time). The result does not depend on it: environments are
    /// independent, and each update's noise is drawn on the main thread first.
    pub threads: usize,
    /// Gradient steps (per agent) per vector-environment step, as in CleanRL's vectorised
    /// loop: with 15 environments, one update per 15 environment steps by default.
    pub updates_per_step: usize,
    /// Write a checkpoint every this many episodes (reset intervals).
    pub checkpoint_every_episodes: usize,
    /// How the load limit enters learning: `"penalty"` (the paper's shaped reward) or
    /// `"lagrangian"` (reward = power gain, a cost critic and a multiplier, `[lagrangian]`).
    #[serde(skip_serializing_if = "is_default")]
    pub constraint: ConstraintMethod,
    /// Weight of the paper's penalty in the shaped reward (`"penalty"` only): 1 is the paper;
    /// 0.01 puts the penalty (percent points) in the power reward's units (a fraction).
    #[serde(skip_serializing_if = "is_one")]
    pub penalty_scale: f64,
    /// Yaw-activity term: each agent's reward loses this times its turbine's yaw travel in
    /// the control interval, in units of the full rate step (`yaw_rate_deg_s x
    /// control_interval_s`). 0: none (the paper).
    #[serde(skip_serializing_if = "is_zero")]
    pub yaw_travel_cost: f64,
}

/// The constraint method (`[train] constraint`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintMethod {
    /// The paper's shaped reward: r_power + penalty_scale x min(0, Delta_max - Delta), floored.
    #[default]
    Penalty,
    /// SAC-Lagrangian: reward r_power, cost Delta / Delta_max, twin cost critics, one shared
    /// PID multiplier (`lagrangian.rs`).
    Lagrangian,
}

/// The Lagrangian method's multiplier (`[lagrangian]`; `lagrangian.rs` has the rule).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LagrangianConfig {
    /// Target of the smoothed cost Delta / Delta_max: a margin below the limit (1) against
    /// the estimator's noise and the spread between boxes.
    pub cost_target: f64,
    /// Proportional gain (per unit of cost error).
    pub kp: f64,
    /// Integral gain (per unit of cost error and vector step).
    pub ki: f64,
    /// Derivative gain (on rises of the smoothed cost only).
    pub kd: f64,
    /// Starting multiplier.
    pub lambda_init: f64,
    /// Upper clamp of the multiplier (and of its integral).
    pub lambda_max: f64,
    /// Exponential-average factor of the measured cost per vector step (0: no smoothing).
    pub cost_ema: f64,
    /// Environment steps before the multiplier starts to move (default: `sac.learning_starts`
    /// when 0).
    pub warmup_steps: usize,
    /// Discount of the cost critics (0: `sac.gamma`). Delta is already a 10-minute window,
    /// and a critic's estimate grows by about one step's cost per 1/tau updates through its
    /// Polyak target, so with gamma 0.99 (horizon 100) the paper's 10,000 updates leave it at
    /// a third of its value (`reports/pilots/lagrangian-d20`); 0.95 (horizon 20) converges
    /// within the run.
    pub cost_gamma: f64,
    /// Environments (the first `probe_envs` of `env.n_env`) that act with the deterministic
    /// policy, tanh(mean), the one that is exported and runs on the turbine; when > 0 the
    /// multiplier takes their cost instead of the pool's. 0 (the default): every environment
    /// explores and the multiplier measures the stochastic policy, whose tanh-squashed noise
    /// yaws less on average than the exported policy does (`reports/pilots/README.md`).
    #[serde(skip_serializing_if = "is_zero_usize")]
    pub probe_envs: usize,
}

impl Default for LagrangianConfig {
    fn default() -> Self {
        LagrangianConfig {
            cost_target: 0.85,
            kp: 0.5,
            ki: 0.005,
            kd: 0.0,
            lambda_init: 0.0,
            lambda_max: 50.0,
            cost_ema: 0.9,
            warmup_steps: 0,
            cost_gamma: 0.0,
            probe_envs: 0,
        }
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            total_steps: 150_000,
            seed: 1,
            torch_threads: 2,
            threads: 2,
            updates_per_step: 1,
            checkpoint_every_episodes: 1,
            constraint: ConstraintMethod::Penalty,
            penalty_scale: 1.0,
            yaw_travel_cost: 0.0,
        }
    }
}

/// The whole file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Environment.
    pub env: EnvConfig,
    /// SAC.
    pub sac: SacConfig,
    /// Run.
    pub train: TrainConfig,
    /// The Lagrangian method's multiplier (read with `train.constraint = "lagrangian"`).
    #[serde(skip_serializing_if = "is_default")]
    pub lagrangian: LagrangianConfig,
}

impl Config {
    /// Parse TOML text; unknown keys are errors that name the key.
    pub fn from_toml(text: &str) -> Result<Self> {
        let c: Config =
            toml::from_str(text).map_err(|source| Error::Toml { path: None, source })?;
        c.validate()?;
        Ok(c)
    }

    /// Read a TOML file.
    pub fn load(path: &Path) -> Result<(Self, String)> {
        let text = std::fs::read_to_string(path).at(path)?;
        let c = Self::from_toml(&text).map_err(|e| e.in_config_source(path))?;
        Ok((c, text))
    }

    /// Settings that run but that a user should know about: today, a farm wider than the
    /// periodic box, whose outer turbines then see copies of the same turbulence.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let fc = crate::env::farm_config(&self.env);
        let span = wakesteer_sim::layout::lateral_span_m(&fc.turbines_xy_m);
        let width = self.env.box_grid[1] as f64 * self.env.box_spacing_m[1];
        let d = wakesteer_sim::turbine::ROTOR_DIAMETER_M;
        if span + 2.0 * d > width {
            w.push(format!(
                "the farm spans {span:.0} m across the wind but env.box_grid/env.box_spacing_m make \
                 the periodic box {width:.0} m wide: turbines farther apart than half the box see \
                 copies of the same turbulence (give the box at least {:.0} m)",
                span + 2.0 * d
            ));
        }
        w
    }

    /// Ranges a run cannot work with.
    pub fn validate(&self) -> Result<()> {
        let e = &self.env;
        // The physical inputs: the simulator's own checks, named by their config keys.
        let grid = crate::episodes::box_spec(self).grid;
        let physical = || -> Result<(), wakesteer_sim::validate::InvalidInput> {
            use wakesteer_sim::validate as v;
            v::wind_speed("env.ws_ms", e.ws_ms)?;
            v::turbulence_intensity("env.ti", e.ti)?;
            v::spacing_d("env.spacing_d", e.spacing_d)?;
            v::positive_time("env.sim_dt_s", e.sim_dt_s)?;
            v::positive_time("env.yaw_rate_deg_s", e.yaw_rate_deg_s)?;
            v::wind_direction("env.wd_deg", e.wd_deg)?;
            v::box_grid("env.box_grid", "env.box_spacing_m", &grid)
        };
        physical()?;
        if e.layout != "row" {
            let n = wakesteer_sim::layout::load("env.layout", &e.layout)?.len();
            if n != e.n_turbines {
                return Err(Error::Config(format!(
                    "config: env.layout = {:?} has {n} turbines but env.n_turbines = {}",
                    e.layout, e.n_turbines
                )));
            }
        }
        if !(e.yaw_limit_deg > 0.0 && e.yaw_limit_deg <= 90.0) {
            return Err(Error::Config(format!(
                "config: env.yaw_limit_deg = {}: expected (0, 90] deg",
                e.yaw_limit_deg
            )));
        }
        let ratio = e.control_interval_s / e.sim_dt_s;
        if e.sim_dt_s.is_nan()
            || e.sim_dt_s <= 0.0
            || (ratio - ratio.round()).abs() > 1e-9
            || ratio < 1.0
        {
            return Err(Error::Config(
                "config: env.control_interval_s must be a whole multiple of env.sim_dt_s".into(),
            ));
        }
        let max = wakesteer_export::runtime::MAX_ACTORS;
        if e.n_turbines == 0 || e.n_turbines > max || e.n_env == 0 || e.box_pool == 0 {
            return Err(Error::Config(format!(
                "config: need 1..={max} turbines (one actor each in a blob), n_env >= 1 and box_pool >= 1"
            )));
        }
        if e.window_len == 0 || e.window_len > wakesteer_export::runtime::MAX_WINDOW {
            return Err(Error::Config(format!(
                "config: env.window_len must be 1..={}",
                wakesteer_export::runtime::MAX_WINDOW
            )));
        }
        let t = &self.train;
        let l = &self.lagrangian;
        let finite_nonneg = |k: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::Config(format!(
                    "config: {k} = {v}: expected a finite value >= 0"
                )))
            }
        };
        finite_nonneg("env.yaw_deadband_deg", e.yaw_deadband_deg)?;
        finite_nonneg("train.penalty_scale", t.penalty_scale)?;
        finite_nonneg("train.yaw_travel_cost", t.yaw_travel_cost)?;
        for (k, v) in [
            ("lagrangian.kp", l.kp),
            ("lagrangian.ki", l.ki),
            ("lagrangian.kd", l.kd),
            ("lagrangian.lambda_init", l.lambda_init),
            ("lagrangian.lambda_max", l.lambda_max),
        ] {
            finite_nonneg(k, v)?;
        }
        if !(l.cost_target > 0.0 && l.cost_target.is_finite()) {
            return Err(Error::Config(format!(
                "config: lagrangian.cost_target = {}: expected > 0 (a fraction of Delta_max, e.g. 0.85)",
                l.cost_target
            )));
        }
        if !(0.0..1.0).contains(&l.cost_gamma) {
            return Err(Error::Config(format!(
                "config: lagrangian.cost_gamma = {}: expected [0, 1) (0: sac.gamma)",
                l.cost_gamma
            )));
        }
        if l.probe_envs >= e.n_env.max(1) {
            return Err(Error::Config(format!(
                "config: lagrangian.probe_envs = {}: expected fewer than env.n_env = {} (at least one environment explores)",
                l.probe_envs, e.n_env
            )));
        }
        if !(0.0..1.0).contains(&l.cost_ema) {
            return Err(Error::Config(format!(
                "config: lagrangian.cost_ema = {}: expected [0, 1)",
                l.cost_ema
            )));
        }
        if self.sac.batch_size == 0 || self.sac.buffer_size < self.sac.batch_size {
            return Err(Error::Config(
                "config: sac.buffer_size must be >= sac.batch_size >= 1".into(),
            ));
        }
        // Every other number a meaningful range (what each means: the field docs above).
        let range = |k: &str, v: f64, ok: bool, expected: &str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(Error::Config(format!(
                    "config: {k} = {v}: expected {expected}"
                )))
            }
        };
        if let DeltaMax::Pct(d) = e.delta_max {
            range(
                "env.delta_max",
                d,
                d >= 0.0,
                "a finite number of percent points >= 0, or \"none\"",
            )?;
        }
        let ci = e.control_interval_s;
        range("env.control_interval_s", ci, ci > 0.0, "a time > 0 s")?;
        let at_least_one = |k: &str, v: usize| {
            if v >= 1 {
                Ok(())
            } else {
                Err(Error::Config(format!("config: {k} = {v}: expected >= 1")))
            }
        };
        at_least_one("env.reset_interval", e.reset_interval)?;
        let s = &self.sac;
        if s.hidden < 1 {
            return Err(Error::Config(format!(
                "config: sac.hidden = {}: expected >= 1",
                s.hidden
            )));
        }
        range(
            "sac.gamma",
            s.gamma,
            (0.0..1.0).contains(&s.gamma),
            "[0, 1)",
        )?;
        range("sac.tau", s.tau, s.tau > 0.0 && s.tau <= 1.0, "(0, 1]")?;
        for (k, v) in [
            ("sac.policy_lr", s.policy_lr),
            ("sac.q_lr", s.q_lr),
            ("sac.alpha_lr", s.alpha_lr),
            ("sac.alpha_init", s.alpha_init),
        ] {
            range(k, v, v > 0.0, "a finite value > 0")?;
        }
        finite_nonneg("sac.alpha", s.alpha)?;
        at_least_one("sac.policy_frequency", s.policy_frequency)?;
        at_least_one("sac.target_network_frequency", s.target_network_frequency)?;
        at_least_one("train.total_steps", t.total_steps)?;
        at_least_one("train.threads", t.threads)?;
        at_least_one("train.updates_per_step", t.updates_per_step)?;
        at_least_one(
            "train.checkpoint_every_episodes",
            t.checkpoint_every_episodes,
        )?;
        if t.torch_threads < 1 {
            return Err(Error::Config(format!(
                "config: train.torch_threads = {}: expected >= 1",
                t.torch_threads
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_paper_and_unknown_keys_are_rejected_by_name() {
        let c = Config::from_toml("").unwrap();
        assert_eq!(c.env.n_env, 15);
        assert_eq!(c.env.yaw_rate_deg_s, 0.25);
        assert_eq!(c.sac.batch_size, 256);
        let c =
            Config::from_toml("[env]\ndelta_max = \"none\"\n[train]\ntotal_steps = 10").unwrap();
        assert_eq!(c.env.delta_max.pct(), None);
        assert_eq!(c.train.total_steps, 10);
        let e = Config::from_toml("[env]\nyaw_rte_deg_s = 0.5")
            .unwrap_err()
            .to_string();
        assert!(e.contains("yaw_rte_deg_s"), "{e}");
        let e = Config::from_toml("[sacc]\ngamma = 0.9")
            .unwrap_err()
            .to_string();
        assert!(e.contains("sacc"), "{e}");
        assert!(Config::from_toml("[env]\ncontrol_interval_s = 2.5").is_err());
        assert_eq!(DeltaMax::parse("10").unwrap().pct(), Some(10.0));
        assert!(DeltaMax::parse("ten").is_err());
        assert_eq!(c.env.del_estimator, DelEstimator::Surrogate);
        let c = Config::from_toml("[env]\ndel_estimator = \"rainflow\"").unwrap();
        assert_eq!(c.env.del_estimator, DelEstimator::Rainflow);
        let e = Config::from_toml("[env]\ndel_estimator = \"hawc2\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("hawc2") || e.contains("del_estimator"), "{e}");
    }

    #[test]
    fn a_farm_wider_than_the_box_is_warned_about_and_grid9_is_not() {
        assert!(Config::from_toml("").unwrap().warnings().is_empty());
        let wide = Config::from_toml("[env]\nn_turbines = 9\nlayout = \"grid3x3\"").unwrap();
        assert!(
            wide.warnings()[0].contains("env.box_grid"),
            "{:?}",
            wide.warnings()
        );
        let grid9 = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/grid9.toml");
        let (g, _) = Config::load(std::path::Path::new(grid9)).unwrap();
        assert_eq!(g.env.n_turbines, 9);
        assert!(g.warnings().is_empty(), "{:?}", g.warnings());
    }

    #[test]
    fn the_wake_model_is_chosen_in_env_wake_and_saved_with_the_run() {
        use wakesteer_sim::wake::{DeflectionKind, SuperpositionKind};
        let c =
            Config::from_toml("[env.wake]\ndeflection = \"jimenez\"\nsuperposition = \"squared\"")
                .unwrap();
        assert_eq!(c.env.wake.deflection, DeflectionKind::Jimenez);
        let farm = crate::env::farm_config(&c.env);
        assert_eq!(farm.wake.superposition, SuperpositionKind::Squared);
        // The saved config (what `trainer train` writes) names it and reads back the same.
        let saved = toml::to_string(&c).unwrap();
        assert!(saved.contains("[env.wake]") && saved.contains("deflection = \"jimenez\""));
        assert_eq!(Config::from_toml(&saved).unwrap(), c);
        let e = Config::from_toml("[env.wake]\ndeflection = \"magic\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("magic") || e.contains("deflection"), "{e}");
        let e = Config::from_toml("[env.wake]\ndeflexion = \"jimenez\"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("deflexion"), "{e}");
        // A layout preset in the wind frame: row3 at 270 deg is the default row bit for bit.
        let r = Config::from_toml("[env]\nlayout = \"row3\"\nwd_deg = 270.0").unwrap();
        assert_eq!(
            crate::env::farm_config(&r.env).turbines_xy_m,
            crate::env::farm_config(&Config::default().env).turbines_xy_m
        );
        let turned = Config::from_toml("[env]\nlayout = \"row3\"\nwd_deg = 0.0").unwrap();
        let f = crate::env::farm_config(&turned.env);
        assert_eq!(f.wd_deg, 0.0);
        assert!(
            f.turbines_xy_m.iter().all(|p| p.0 == 0.0),
            "a west-east row across a north wind"
        );
        assert!(Config::from_toml("[env]\nwd_deg = 400")
            .unwrap_err()
            .to_string()
            .contains("env.wd_deg"));
        // The paper config spells out the defaults.
        let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/paper.toml");
        let (p, _) = Config::load(std::path::Path::new(paper)).unwrap();
        assert_eq!(p.env.wake, wakesteer_sim::WakeModels::default());
    }

    #[test]
    fn values_that_mean_nothing_are_refused_by_key() {
        for (toml, key) in [
            ("[env]\ndelta_max = nan", "env.delta_max"),
            ("[env]\ndelta_max = -5.0", "env.delta_max"),
            ("[env]\ndelta_max = inf", "env.delta_max"),
            ("[env]\nreset_interval = 0", "env.reset_interval"),
            ("[env]\ncontrol_interval_s = inf", "env.control_interval_s"),
            ("[sac]\ngamma = 1.0", "sac.gamma"),
            ("[sac]\ntau = 0.0", "sac.tau"),
            ("[sac]\nq_lr = nan", "sac.q_lr"),
            ("[sac]\nhidden = 0", "sac.hidden"),
            ("[sac]\nalpha = -0.1", "sac.alpha"),
            ("[sac]\npolicy_frequency = 0", "sac.policy_frequency"),
            ("[train]\ntotal_steps = 0", "train.total_steps"),
            ("[train]\nthreads = 0", "train.threads"),
            ("[train]\ntorch_threads = 0", "train.torch_threads"),
            ("[train]\nupdates_per_step = 0", "train.updates_per_step"),
            (
                "[env]\nn_env = 4\n[lagrangian]\nprobe_envs = 4",
                "lagrangian.probe_envs",
            ),
        ] {
            let e = Config::from_toml(toml).expect_err(toml).to_string();
            assert!(e.contains(key), "{toml}: {e}");
        }
        assert_eq!(
            Config::from_toml("[env]\ndelta_max = 0.0")
                .unwrap()
                .env
                .delta_max
                .pct(),
            Some(0.0)
        );
        for p in [
            "paper.toml",
            "quick.toml",
            "grid9.toml",
            "paper-lagrangian.toml",
            "ablation/lagrangian-no-yaw-term.toml",
            "ablation/penalty-power-units.toml",
        ] {
            let path = format!("{}/../configs/{p}", env!("CARGO_MANIFEST_DIR"));
            Config::load(std::path::Path::new(&path)).unwrap();
        }
    }
}
