//! The farm's one Lagrange multiplier for the load constraint, updated by a PID rule
//! (Stooke, Achiam & Abbeel 2020, "Responsive safety in RL by PID Lagrangian methods").
//!
//! The constraint is `E[c] <= target` on the per-step cost `c = Delta / Delta_max` (the
//! max-to-max DEL increase, dimensionless), with `target = cost_target` (below 1: a margin
//! under the limit against the estimator's noise). Every vector step the measured cost,
//! pooled over the environments, enters an exponential moving average `J`; after the
//! warm-up, with the error `e = J - target`:
//!
//! - integral `I <- clamp(I + ki e, 0, lambda_max)` (anti-windup: it never goes below 0,
//!   so a long stretch inside the limit does not bank credit), with `ki_below_target` in
//!   place of `ki` while `e < 0` when it is set (lambda falls at a rate of its own);
//! - derivative `D = kd max(0, J - J_prev)` (only a rising cost pushes);
//! - `lambda = clamp(kp e + I + D, 0, lambda_max)`.
//!
//! So lambda rises while the cost is above target and decays to zero below it. No libtorch
//! here: it is plain arithmetic on the measured cost.

use crate::config::LagrangianConfig;

/// The multiplier's state; what a checkpoint stores.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Multiplier {
    /// Current multiplier (>= 0).
    pub lambda: f64,
    /// Integral term (in [0, lambda_max]).
    pub integral: f64,
    /// Smoothed measured cost J (None before the first measurement).
    pub cost_ema: Option<f64>,
    /// J at the previous update (for the derivative term).
    pub prev_cost: f64,
}

impl Multiplier {
    /// A multiplier at `lambda_init`.
    pub fn new(cfg: &LagrangianConfig) -> Self {
        let lambda = cfg.lambda_init.clamp(0.0, cfg.lambda_max);
        Multiplier {
            lambda,
            integral: lambda,
            cost_ema: None,
            prev_cost: 0.0,
        }
    }

    /// Take one vector step's pooled measured cost; `active` is false during the warm-up
    /// (the average follows the cost, lambda stays where it is). A non-finite cost is
    /// ignored, so one bad step cannot poison the multiplier.
    pub fn observe(&mut self, cfg: &LagrangianConfig, cost: f64, active: bool) {
        if !cost.is_finite() {
            return;
        }
        let j = match self.cost_ema {
            None => cost,
            Some(prev) => cfg.cost_ema * prev + (1.0 - cfg.cost_ema) * cost,
        };
        let prev = self.cost_ema.unwrap_or(j);
        self.cost_ema = Some(j);
        if !active {
            self.prev_cost = j;
            return;
        }
        let e = j - cfg.cost_target;
        let ki = if e < 0.0 && cfg.ki_below_target > 0.0 {
            cfg.ki_below_target
        } else {
            cfg.ki
        };
        self.integral = (self.integral + ki * e).clamp(0.0, cfg.lambda_max);
        let d = cfg.kd * (j - prev).max(0.0);
        self.lambda = (cfg.kp * e + self.integral + d).clamp(0.0, cfg.lambda_max);
        self.prev_cost = j;
    }

    /// The smoothed measured cost (0 before the first measurement).
    pub fn cost(&self) -> f64 {
        self.cost_ema.unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rises_above_target_and_decays_to_zero_below() {
        let cfg = LagrangianConfig::default();
        let mut m = Multiplier::new(&cfg);
        assert_eq!(m.lambda, 0.0);
        // Warm-up: nothing moves.
        for _ in 0..100 {
            m.observe(&cfg, 3.0, false);
        }
        assert_eq!(m.lambda, 0.0);
        // Cost at 2x the limit: lambda rises monotonically (after the average settles).
        let mut last = 0.0;
        for k in 0..2000 {
            m.observe(&cfg, 2.0, true);
            assert!(m.lambda.is_finite() && m.lambda >= 0.0 && m.lambda <= cfg.lambda_max);
            if k > 200 {
                assert!(m.lambda >= last, "step {k}: {} < {last}", m.lambda);
            }
            last = m.lambda;
        }
        assert!(m.lambda > 1.0, "lambda only reached {}", m.lambda);
        // Cost well inside: decays to exactly zero and stays there (anti-windup).
        for _ in 0..20_000 {
            m.observe(&cfg, 0.2, true);
        }
        assert_eq!(m.lambda, 0.0);
        assert_eq!(m.integral, 0.0);
        // Non-finite costs are ignored; huge ones are clamped.
        m.observe(&cfg, f64::NAN, true);
        m.observe(&cfg, f64::INFINITY, true);
        assert_eq!(m.lambda, 0.0);
        for _ in 0..1_000_000 {
            m.observe(&cfg, 1e12, true);
        }
        assert_eq!(m.lambda, cfg.lambda_max);
    }

    #[test]
    fn ki_below_target_only_speeds_the_fall() {
        // The excess cost's setting: a small target, errors below it small.
        let slow = LagrangianConfig {
            cost_target: 0.02,
            lambda_init: 4.0,
            ..LagrangianConfig::default()
        };
        let fast = LagrangianConfig {
            ki_below_target: 0.2,
            ..slow.clone()
        };
        let (mut a, mut b) = (Multiplier::new(&slow), Multiplier::new(&fast));
        // Above target both rise alike (same ki).
        for _ in 0..50 {
            a.observe(&slow, 0.1, true);
            b.observe(&fast, 0.1, true);
        }
        assert_eq!(a, b);
        assert!(a.lambda > 4.0);
        // Inside (cost 0): the default gain barely moves lambda, the fall gain brings it
        // to zero, monotonically, and it stays finite and clamped.
        let mut last = b.lambda;
        for _ in 0..2000 {
            a.observe(&slow, 0.0, true);
            b.observe(&fast, 0.0, true);
            assert!(b.lambda <= last && b.lambda >= 0.0);
            last = b.lambda;
        }
        assert!(a.lambda > 3.0, "the default gain fell to {}", a.lambda);
        assert_eq!(b.lambda, 0.0);
        assert_eq!(b.integral, 0.0);
    }
}
