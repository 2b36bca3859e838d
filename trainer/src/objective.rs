//! What each agent learns from, per control step: its reward and the constraint cost, built
//! from the environment's reward parts (`reward.rs`) by the method chosen in `[train]`.
//!
//! - `constraint = "penalty"` (the paper): reward `max(r_power + s r_penalty, -10)` with
//!   `s = penalty_scale` (1 is the paper's shaped reward bit for bit: `r_total`); no cost.
//! - `constraint = "lagrangian"`: reward `r_power` (a fraction); cost `Delta / Delta_max`
//!   (dimensionless, the same max-to-max Delta in percent points over the limit), or with
//!   `lagrangian.cost = "delta_excess"` only its part above `excess_from x Delta_max`,
//!   which the cost critics and the multiplier read (`lagrangian.rs`). Unconstrained: cost 0.
//!
//! Either way, `yaw_travel_cost > 0` subtracts `yaw_travel_cost x travel_i / full_step` from
//! agent i's reward, `travel_i` its turbine's yaw travel over the interval and `full_step`
//! the rate limit's step (`yaw_rate_deg_s x control_interval_s`): the yaw-activity term.

use crate::config::{Config, ConstraintMethod, CostKind};
use crate::env::StepResult;
use crate::reward::REWARD_FLOOR;

/// One step's learning signal.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// Reward per agent.
    pub rewards: Vec<f32>,
    /// Constraint cost (shared by all agents; 0 for the penalty method).
    pub cost: f32,
}

/// Whether the run's learners carry cost critics (Lagrangian with a finite limit).
pub fn uses_cost(cfg: &Config) -> bool {
    cfg.train.constraint == ConstraintMethod::Lagrangian && cfg.env.delta_max.pct().is_some()
}

/// The learning signal of one environment step.
pub fn signal(cfg: &Config, r: &StepResult) -> Signal {
    let t = &cfg.train;
    let (shared, cost) = match t.constraint {
        ConstraintMethod::Penalty => {
            let total = if t.penalty_scale == 1.0 {
                r.reward.r_total
            } else {
                (r.reward.r_power + t.penalty_scale * r.reward.r_penalty).max(REWARD_FLOOR)
            };
            (total, 0.0)
        }
        ConstraintMethod::Lagrangian => {
            let l = &cfg.lagrangian;
            let cost = cfg.env.delta_max.pct().map_or(0.0, |dm| {
                let dm = dm.max(1e-9);
                match l.cost {
                    CostKind::DeltaRatio => r.reward.delta_pct / dm,
                    CostKind::DeltaExcess => {
                        (r.reward.delta_pct - l.excess_from * dm).max(0.0) / dm
                    }
                }
            });
            (r.reward.r_power, cost)
        }
    };
    let full_step = cfg.env.yaw_rate_deg_s * cfg.env.control_interval_s;
    let rewards = (0..cfg.env.n_turbines)
        .map(|i| {
            if t.yaw_travel_cost > 0.0 {
                let travel = r.yaw_travel_deg.get(i).copied().unwrap_or(0.0);
                (shared - t.yaw_travel_cost * travel / full_step) as f32
            } else {
                shared as f32
            }
        })
        .collect();
    Signal {
        rewards,
        cost: cost as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reward::reward;

    fn step(delta_agent: f64, travel: Vec<f64>) -> StepResult {
        StepResult {
            obs: vec![],
            reward: reward(3150.0, 3000.0, &[delta_agent], &[1000.0], Some(20.0)),
            power_agent_kw: 3150.0,
            power_baseline_kw: 3000.0,
            del_agent: vec![],
            del_baseline: vec![],
            surrogate: Default::default(),
            rainflow: None,
            truncated: false,
            yaw_travel_deg: travel,
        }
    }

    #[test]
    fn penalty_lagrangian_and_yaw_term() {
        let mut cfg = Config::default();
        cfg.env.n_turbines = 2;
        // 30 pp over a 20 pp limit: the paper's reward is r_total exactly.
        let r = step(1300.0, vec![0.0, 2.5]);
        let s = signal(&cfg, &r);
        assert_eq!(s.rewards, vec![r.reward.r_total as f32; 2]);
        assert_eq!(s.cost, 0.0);
        cfg.train.penalty_scale = 0.01;
        let s = signal(&cfg, &r);
        assert!(
            (s.rewards[0] as f64 - (0.05 - 0.1)).abs() < 1e-6,
            "{:?}",
            s.rewards
        );
        cfg.train.constraint = ConstraintMethod::Lagrangian;
        let s = signal(&cfg, &r);
        assert!((s.rewards[0] - 0.05).abs() < 1e-6);
        assert!((s.cost - 1.5).abs() < 1e-6, "Delta 30 / Delta_max 20");
        // The excess: only Delta above 0.9 x 20 = 18 pp costs, (30 - 18) / 20 = 0.6; and
        // a Delta within it costs nothing.
        cfg.lagrangian.cost = CostKind::DeltaExcess;
        assert!((signal(&cfg, &r).cost - 0.6).abs() < 1e-6);
        assert_eq!(
            signal(&cfg, &step(1150.0, vec![0.0, 0.0])).cost,
            0.0,
            "Delta 15"
        );
        cfg.lagrangian.cost = CostKind::DeltaRatio;
        // The yaw term: a full rate step costs yaw_travel_cost, per turbine.
        cfg.train.yaw_travel_cost = 0.01;
        let s = signal(&cfg, &r);
        assert!((s.rewards[0] - 0.05).abs() < 1e-6);
        assert!((s.rewards[1] - 0.04).abs() < 1e-6, "{:?}", s.rewards);
        cfg.env.delta_max = crate::config::DeltaMax::parse("none").unwrap();
        assert!(!uses_cost(&cfg));
        assert_eq!(signal(&cfg, &r).cost, 0.0);
    }
}
