//! The run file (TOML): `[env]` (this crate's environment), `[sac]`, `[train]` and
//! `[lagrangian]` (the trainer's learning), `[validation]` (which snapshot a run exports). Every section and key has the paper's value as
//! default; unknown keys are rejected by name (`deny_unknown_fields`), so a typo never
//! silently falls back to a default, and [`Config::validate`] checks every range.

mod env;
mod learning;
#[cfg(test)]
mod tests;
mod validation;

pub use env::{ActionMode, DelEstimator, DeltaMax, DeltaMaxName, EnvConfig};
pub use learning::{
    ConstraintMethod, CostKind, CostPooling, LagrangianConfig, PolicyExport, SacConfig, TrainConfig,
};
pub use validation::ValidationConfig;

use crate::error::{Error, IoAt, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Keys added after the paper's set-up are left out of the saved config while at their
/// defaults, so a run's config hash (and its blob) stays what it was before they existed.
pub(crate) fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

pub(crate) fn is_true(x: &bool) -> bool {
    *x
}

pub(crate) fn is_zero_usize(x: &usize) -> bool {
    *x == 0
}

pub(crate) fn is_one(x: &f64) -> bool {
    *x == 1.0
}

pub(crate) fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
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
    /// Which snapshot the run exports, chosen on held-out validation boxes (off by default).
    #[serde(skip_serializing_if = "is_default")]
    pub validation: ValidationConfig,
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
    /// periodic box ([`wakesteer_sim::box_width_warning`], the one check), whose outer
    /// turbines then see copies of the same turbulence.
    pub fn warnings(&self) -> Vec<String> {
        let spec = crate::env::farm_spec(&self.env);
        spec.farm_config("env.layout")
            .ok()
            .and_then(|fc| wakesteer_sim::box_width_warning(&fc.turbines_xy_m, spec.box_grid.ly()))
            .map(|w| format!("{w} (env.box_grid, env.box_spacing_m)"))
            .into_iter()
            .collect()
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
        if e.layout != wakesteer_sim::farm::spec::ROW_LAYOUT {
            let n = crate::env::farm_config(e)?.turbines_xy_m.len();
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
        if let Some(band) = e.yaw_deadband_unconstrained_deg {
            finite_nonneg("env.yaw_deadband_unconstrained_deg", band)?;
        }
        finite_nonneg("train.penalty_scale", t.penalty_scale)?;
        finite_nonneg("train.yaw_travel_cost", t.yaw_travel_cost)?;
        if t.warm_start_static_boxes > 0 {
            if e.action_mode != ActionMode::Setpoint {
                return Err(Error::Config(
                    "config: train.warm_start_static_boxes needs env.action_mode = \"setpoint\""
                        .into(),
                ));
            }
            if !t.warm_start_yaw_deg.is_empty() {
                return Err(Error::Config(
                    "config: train.warm_start_static_boxes and train.warm_start_yaw_deg both set: give one warm start".into(),
                ));
            }
            if t.warm_start_static_boxes > e.box_pool.max(1) {
                return Err(Error::Config(format!(
                    "config: train.warm_start_static_boxes = {}: expected at most env.box_pool = {}",
                    t.warm_start_static_boxes, e.box_pool
                )));
            }
        }
        let [coarse, fine] = t.warm_start_static_grid_deg;
        if !(fine > 0.0 && coarse >= fine && coarse.is_finite()) {
            return Err(Error::Config(format!(
                "config: train.warm_start_static_grid_deg = [{coarse}, {fine}]: expected [coarse, fine] deg with coarse >= fine > 0"
            )));
        }
        if !(t.warm_start_static_margin > 0.0 && t.warm_start_static_margin.is_finite()) {
            return Err(Error::Config(format!(
                "config: train.warm_start_static_margin = {}: expected a finite fraction of Delta_max > 0",
                t.warm_start_static_margin
            )));
        }
        if !t.warm_start_yaw_deg.is_empty() {
            if e.action_mode != ActionMode::Setpoint {
                return Err(Error::Config(
                    "config: train.warm_start_yaw_deg needs env.action_mode = \"setpoint\"".into(),
                ));
            }
            if t.warm_start_yaw_deg.len() != e.n_turbines {
                return Err(Error::Config(format!(
                    "config: train.warm_start_yaw_deg has {} values for {} turbines",
                    t.warm_start_yaw_deg.len(),
                    e.n_turbines
                )));
            }
            if let Some(y) = t
                .warm_start_yaw_deg
                .iter()
                .find(|y| !y.is_finite() || y.abs() >= e.yaw_limit_deg)
            {
                return Err(Error::Config(format!(
                    "config: train.warm_start_yaw_deg = {y}: expected inside +-env.yaw_limit_deg = {}",
                    e.yaw_limit_deg
                )));
            }
        }
        for (k, v) in [
            ("lagrangian.kp", l.kp),
            ("lagrangian.ki", l.ki),
            ("lagrangian.ki_below_target", l.ki_below_target),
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
        if !(l.export_cost_max > 0.0 && l.export_cost_max.is_finite()) {
            return Err(Error::Config(format!(
                "config: lagrangian.export_cost_max = {}: expected a finite value > 0 (1: within Delta_max)",
                l.export_cost_max
            )));
        }
        if !(l.excess_from.is_finite() && l.excess_from >= 0.0) {
            return Err(Error::Config(format!(
                "config: lagrangian.excess_from = {}: expected a finite fraction of Delta_max >= 0",
                l.excess_from
            )));
        }
        if l.export == PolicyExport::BestProbe && l.probe_envs == 0 {
            return Err(Error::Config(
                "config: lagrangian.export = \"best_probe\" needs lagrangian.probe_envs > 0 (the probes score the episodes)".into(),
            ));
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
        self.validate_validation()?;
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
