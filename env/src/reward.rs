//! The paper's shaped reward, one shared scalar for all agents, per control step:
//!
//! - power gain `r_power = P_agent / P_baseline - 1` (farm power over the interval, kW / kW:
//!   a fraction);
//! - DEL increase `Delta = 100 (max_i DEL_agent,i / max_i DEL_baseline,i - 1)`, percent
//!   points: the max-to-max ratio of the turbines' 10-minute damage-equivalent loads (kNm);
//! - penalty `r_penalty = Delta_max - Delta` (pp, <= 0) if `Delta > Delta_max`, else 0;
//! - total `r_total = max(r_power + r_penalty, -10)` (the paper adds the fraction and the
//!   percent points as they are; `[train] penalty_scale` in the trainer's learning signal
//!   weighs them otherwise).

/// The reward's parts for one control step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reward {
    /// Relative farm-power gain over the baseline.
    pub r_power: f64,
    /// DEL increase, max-to-max, percent points.
    pub delta_pct: f64,
    /// Penalty (<= 0), percent points.
    pub r_penalty: f64,
    /// Clipped total.
    pub r_total: f64,
}

/// Lower clip of the total reward (paper).
pub const REWARD_FLOOR: f64 = -10.0;

/// The reward from the step's mean farm powers (kW) and each turbine's DEL estimate (kNm);
/// `delta_max_pct = None` is the unconstrained case.
pub fn reward(
    p_agent_kw: f64,
    p_baseline_kw: f64,
    del_agent: &[f64],
    del_baseline: &[f64],
    delta_max_pct: Option<f64>,
) -> Reward {
    let r_power = if p_baseline_kw > 0.0 {
        p_agent_kw / p_baseline_kw - 1.0
    } else {
        0.0
    };
    let delta_pct = wakesteer_sim::loads::max_to_max_delta_pct(del_agent, del_baseline);
    let r_penalty = match delta_max_pct {
        Some(dm) if delta_pct > dm => dm - delta_pct,
        _ => 0.0,
    };
    Reward {
        r_power,
        delta_pct,
        r_penalty,
        r_total: (r_power + r_penalty).max(REWARD_FLOOR),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_cases() {
        // 5 % more power, DELs max 1100 vs max 1000: Delta = 10 points, under a 20 % limit.
        let r = reward(
            3150.0,
            3000.0,
            &[900.0, 1100.0, 800.0],
            &[1000.0, 950.0, 700.0],
            Some(20.0),
        );
        assert!((r.r_power - 0.05).abs() < 1e-12);
        assert!((r.delta_pct - 10.0).abs() < 1e-9);
        assert_eq!(r.r_penalty, 0.0);
        assert!((r.r_total - 0.05).abs() < 1e-12);
        // Same, 5 % limit: penalty 5 - 10 = -5 points; total 0.05 - 5.
        let r = reward(
            3150.0,
            3000.0,
            &[900.0, 1100.0, 800.0],
            &[1000.0, 950.0, 700.0],
            Some(5.0),
        );
        assert!((r.r_penalty + 5.0).abs() < 1e-9);
        assert!((r.r_total - (0.05 - 5.0)).abs() < 1e-9);
        // Max-to-max: the agent's max is compared with the baseline's max, whichever turbines.
        let r = reward(
            3000.0,
            3000.0,
            &[1300.0, 100.0],
            &[100.0, 1000.0],
            Some(10.0),
        );
        assert!((r.delta_pct - 30.0).abs() < 1e-9);
        assert!((r.r_penalty + 20.0).abs() < 1e-9);
        // A big violation is clipped at -10.
        let r = reward(2000.0, 3000.0, &[2000.0], &[1000.0], Some(10.0));
        assert!((r.r_penalty + 90.0).abs() < 1e-9);
        assert_eq!(r.r_total, -10.0);
        // Unconstrained: never a penalty.
        let r = reward(2700.0, 3000.0, &[5000.0], &[1000.0], None);
        assert_eq!(r.r_penalty, 0.0);
        assert!((r.r_total + 0.1).abs() < 1e-12);
        // Just below the limit: no penalty; just above: a small one.
        assert_eq!(
            reward(1.0, 1.0, &[1.199], &[1.0], Some(20.0)).r_penalty,
            0.0
        );
        assert!((reward(1.0, 1.0, &[1.201], &[1.0], Some(20.0)).r_penalty + 0.1).abs() < 1e-9);
    }
}
