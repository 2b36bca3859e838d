//! Which policy a Lagrangian run exports: the last snapshot, or the best feasible one by its
//! deterministic probes.
//!
//! The multiplier and the policy oscillate together (`reports/pilots/README.md`: episodes
//! that steer to the intermediate solution alternate with episodes that hold still), so the
//! snapshot at the last step is a draw from that cycle. The probe environments
//! (`lagrangian.probe_envs`) act with the deterministic policy, the one that is exported, on
//! training boxes at every step: a running evaluation on training data. With
//! `lagrangian.export = "best_probe"` each episode's probes are scored over its second half
//! (after the developed-flow transient of the episode start), and the policy at the end of
//! the episode with the highest probe power gain whose probe cost stayed within
//! `export_cost_max` (1: within Delta_max) is kept (`best_policy.bin`) and exported as `policy.bin`; the last snapshot
//! goes to `last_policy.bin`. Model selection on training boxes only: the study's
//! evaluation box stays unseen.

/// The probes' mean power gain and cost over one episode's second half.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeScore {
    /// Mean `r_power` of the probe environments (a fraction).
    pub power: f64,
    /// Mean constraint cost `Delta / Delta_max` of the probe environments.
    pub cost: f64,
}

/// The best feasible episode so far and the running sums of the current one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeTracker {
    /// Best feasible episode so far and the environment step at its end.
    pub best: Option<(ProbeScore, usize)>,
    power_sum: f64,
    cost_sum: f64,
    samples: usize,
}

impl ProbeTracker {
    /// Add one probe environment's step (its power gain and cost).
    pub fn observe(&mut self, power: f64, cost: f64) {
        if power.is_finite() && cost.is_finite() {
            self.power_sum += power;
            self.cost_sum += cost;
            self.samples += 1;
        }
    }

    /// Close the episode that ended at `step`: true if its probes were feasible (mean cost
    /// <= `cost_max`) and gained more than every earlier feasible episode, which then
    /// becomes the best. `active` false (before the multiplier's warm-up ends) only resets.
    pub fn end_episode(&mut self, cost_max: f64, active: bool, step: usize) -> bool {
        let n = self.samples;
        let score = ProbeScore {
            power: self.power_sum / n.max(1) as f64,
            cost: self.cost_sum / n.max(1) as f64,
        };
        self.power_sum = 0.0;
        self.cost_sum = 0.0;
        self.samples = 0;
        if !active || n == 0 || score.cost > cost_max {
            return false;
        }
        let better = self.best.is_none_or(|(b, _)| score.power > b.power);
        if better {
            self.best = Some((score, step));
        }
        better
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_best_feasible_episode_only() {
        let mut t = ProbeTracker::default();
        let episode = |t: &mut ProbeTracker, power: f64, cost: f64, active: bool, step| {
            for _ in 0..10 {
                t.observe(power, cost);
            }
            t.end_episode(0.7, active, step)
        };
        assert!(!episode(&mut t, 0.5, 0.1, false, 1), "warm-up: never kept");
        assert!(episode(&mut t, 0.05, 0.6, true, 2));
        assert!(!episode(&mut t, 0.40, 1.5, true, 3), "over the target");
        assert!(
            !episode(&mut t, 0.01, 0.0, true, 4),
            "holding still gains less"
        );
        assert!(episode(&mut t, 0.12, 0.69, true, 5));
        assert_eq!(t.best.unwrap().1, 5);
        assert!((t.best.unwrap().0.power - 0.12).abs() < 1e-12);
        t.observe(f64::NAN, 0.0);
        assert!(!t.end_episode(0.7, true, 6), "no finite sample: no score");
    }
}
