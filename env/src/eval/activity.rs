//! Yaw activity of one evaluation, per turbine, for the agents' and the greedy baseline's
//! farm: what a turbine owner watches on the yaw drive.
//!
//! Computed from the actual yaw angle (the simulated drive's position, not the command) at
//! every control step of the analysis region; the first sample is the position just before
//! the region's first step, so `N` analysis steps give `N` intervals and `N x dt` seconds.
//!
//! - **Travel**, deg/h: the sum of `|yaw[k+1] - yaw[k]|` over the region, per hour.
//! - **Reversals**, 1/h: sign changes of the motion `yaw[k+1] - yaw[k]`, counting only steps
//!   that move by more than [`MOTION_THRESHOLD_DEG`]; a hold between two opposite motions
//!   still counts as one reversal (up, hold, down).
//! - **Duty**, fraction: the time the drive is moving over the region's time. The simulated
//!   drive holds each setpoint for a whole control interval and moves toward it at its rate
//!   limit, then stops, so a step of `|d|` degrees moved for `min(|d| / rate, dt)` seconds:
//!   exact for this drive, and `duty = travel / (rate x time)` up to the threshold.
//!
//! The threshold, 0.001 deg per control step (4 ms of motion at 0.25 deg/s), keeps the f32
//! rounding of setpoints that the runtime hands back (about 2e-6 deg at 20 deg) from counting
//! as motion; the time series prints yaw to the same 0.001 deg.
//!
//! Acceptance limits per turbine: at most [`MAX_TRAVEL_DEG_PER_H`] (WFCRL's cap of 10 % duty
//! at 0.25 deg/s is 90 deg/h) and [`MAX_REVERSALS_PER_H`].

use serde::{Deserialize, Serialize};

/// A step moving by at most this much (deg) is no motion (reversals and duty).
pub const MOTION_THRESHOLD_DEG: f64 = 1e-3;
/// Acceptance limit: yaw travel per turbine, deg per hour (10 % duty at 0.25 deg/s).
pub const MAX_TRAVEL_DEG_PER_H: f64 = 90.0;
/// Acceptance limit: yaw-direction reversals per turbine per hour.
pub const MAX_REVERSALS_PER_H: f64 = 12.0;

/// One turbine's yaw activity over a time series.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct YawActivity {
    /// Yaw travel, deg per hour.
    pub travel_deg_per_h: f64,
    /// Yaw-direction reversals per hour.
    pub reversals_per_h: f64,
    /// Fraction of the time the yaw drive is moving.
    pub duty: f64,
}

impl YawActivity {
    /// Within both acceptance limits (travel and reversals).
    pub fn within_limits(&self) -> bool {
        self.travel_deg_per_h <= MAX_TRAVEL_DEG_PER_H && self.reversals_per_h <= MAX_REVERSALS_PER_H
    }
}

/// Yaw activity of one turbine's yaw angles `yaw` (deg) sampled every `dt_s`, the drive
/// moving at `rate_deg_s` when it moves. Fewer than two samples: no activity.
pub fn yaw_activity(yaw: &[f64], dt_s: f64, rate_deg_s: f64) -> YawActivity {
    let secs = yaw.len().saturating_sub(1) as f64 * dt_s;
    if secs <= 0.0 {
        return YawActivity::default();
    }
    let (mut travel, mut reversals, mut moving_s) = (0.0, 0usize, 0.0);
    let mut last_dir = 0i8;
    for w in yaw.windows(2) {
        let d = w[1] - w[0];
        travel += d.abs();
        if d.abs() <= MOTION_THRESHOLD_DEG {
            continue;
        }
        let dir = if d > 0.0 { 1 } else { -1 };
        if last_dir != 0 && dir != last_dir {
            reversals += 1;
        }
        last_dir = dir;
        moving_s += if rate_deg_s > 0.0 {
            (d.abs() / rate_deg_s).min(dt_s)
        } else {
            dt_s
        };
    }
    let hours = secs / 3600.0;
    YawActivity {
        travel_deg_per_h: travel / hours,
        reversals_per_h: reversals as f64 / hours,
        duty: moving_s / secs,
    }
}

/// One turbine's yaw activity in both farms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TurbineActivity {
    /// The agents' farm (the policy through the runtime).
    pub agents: YawActivity,
    /// The greedy baseline farm.
    pub baseline: YawActivity,
    /// The agents' turbine is within both acceptance limits.
    pub agents_within_limits: bool,
}

/// The yaw-activity part of the evaluation summary (`[yaw]` in `summary.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct YawSummary {
    /// Motion threshold per control step, deg.
    pub motion_threshold_deg: f64,
    /// The yaw drive's rate limit, deg/s (duty assumes this speed when moving).
    pub rate_deg_s: f64,
    /// Acceptance limit on travel, deg/h.
    pub max_travel_deg_per_h: f64,
    /// Acceptance limit on reversals, 1/h.
    pub max_reversals_per_h: f64,
    /// Length of the analysed series, h.
    pub hours: f64,
    /// Per turbine, in turbine order.
    pub turbines: Vec<TurbineActivity>,
}

impl Default for YawSummary {
    fn default() -> Self {
        YawSummary {
            motion_threshold_deg: MOTION_THRESHOLD_DEG,
            rate_deg_s: 0.25,
            max_travel_deg_per_h: MAX_TRAVEL_DEG_PER_H,
            max_reversals_per_h: MAX_REVERSALS_PER_H,
            hours: 0.0,
            turbines: Vec::new(),
        }
    }
}

impl YawSummary {
    /// From per-turbine yaw series of both farms (`agents[i]`, `baseline[i]`; each starting
    /// with the position before the first analysed step).
    pub fn from_series(agents: &[Vec<f64>], baseline: &[Vec<f64>], dt_s: f64, rate: f64) -> Self {
        let turbines = agents
            .iter()
            .zip(baseline)
            .map(|(a, b)| {
                let agents = yaw_activity(a, dt_s, rate);
                TurbineActivity {
                    agents,
                    baseline: yaw_activity(b, dt_s, rate),
                    agents_within_limits: agents.within_limits(),
                }
            })
            .collect();
        YawSummary {
            rate_deg_s: rate,
            hours: agents
                .first()
                .map_or(0.0, |a| a.len().saturating_sub(1) as f64 * dt_s / 3600.0),
            turbines,
            ..Default::default()
        }
    }

    /// The agents' largest travel and reversals over the turbines (None without turbines:
    /// a summary written before yaw activity was recorded).
    pub fn agents_max(&self) -> Option<(f64, f64)> {
        (!self.turbines.is_empty()).then(|| {
            self.turbines.iter().fold((0.0f64, 0.0f64), |(t, r), x| {
                (
                    t.max(x.agents.travel_deg_per_h),
                    r.max(x.agents.reversals_per_h),
                )
            })
        })
    }

    /// The agents' travel and reversals summed over the turbines.
    pub fn agents_total(&self) -> (f64, f64) {
        self.turbines.iter().fold((0.0, 0.0), |(t, r), x| {
            (t + x.agents.travel_deg_per_h, r + x.agents.reversals_per_h)
        })
    }

    /// Turbines of the agents' farm beyond an acceptance limit.
    pub fn exceeding(&self) -> Vec<usize> {
        (0..self.turbines.len())
            .filter(|&i| !self.turbines[i].agents_within_limits)
            .collect()
    }

    /// The Markdown table of `summary.md`: per turbine, agents against baseline, with the
    /// limits and the exceedances flagged.
    pub fn markdown(&self) -> String {
        if self.turbines.is_empty() {
            return String::new();
        }
        let flag = |v: f64, lim: f64, fmt: String| {
            if v > lim {
                format!("**{fmt} (over {lim})**")
            } else {
                fmt
            }
        };
        let mut t = format!(
            "Yaw activity over the analysis region ({:.2} h of the actual yaw angle, every control \
             step): travel, direction reversals (steps moving more than {} deg) and duty (time the \
             drive moves, at {} deg/s). Acceptance limits per turbine: at most {} deg/h travel and \
             {} reversals/h (WFCRL's cap: 10 % duty at 0.25 deg/s); exceedances in bold.\n\n\
             | turbine | travel, agents / baseline | reversals, agents / baseline | duty, agents / baseline | agents within limits |\n\
             |---|---|---|---|---|\n",
            self.hours,
            self.motion_threshold_deg,
            self.rate_deg_s,
            self.max_travel_deg_per_h,
            self.max_reversals_per_h
        );
        for (i, x) in self.turbines.iter().enumerate() {
            let (a, b) = (&x.agents, &x.baseline);
            t.push_str(&format!(
                "| {i} | {} / {:.1} deg/h | {} / {:.1} /h | {:.1} / {:.1} % | {} |\n",
                flag(
                    a.travel_deg_per_h,
                    self.max_travel_deg_per_h,
                    format!("{:.1}", a.travel_deg_per_h)
                ),
                b.travel_deg_per_h,
                flag(
                    a.reversals_per_h,
                    self.max_reversals_per_h,
                    format!("{:.1}", a.reversals_per_h)
                ),
                b.reversals_per_h,
                100.0 * a.duty,
                100.0 * b.duty,
                if x.agents_within_limits {
                    "yes"
                } else {
                    "**no**"
                }
            ));
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn a_constant_yaw_has_no_activity() {
        let a = yaw_activity(&[12.5; 361], 10.0, 0.25);
        assert_eq!(a, YawActivity::default());
        assert!(a.within_limits());
        assert_eq!(yaw_activity(&[3.0], 10.0, 0.25), YawActivity::default());
    }

    #[test]
    fn a_rate_limited_step_travels_once_without_reversal() {
        // 0 -> 10 deg at 0.25 deg/s, 10 s steps: 2.5 deg per step for 40 s, then held; one
        // hour in all (361 samples, 360 intervals).
        let mut y = vec![0.0, 2.5, 5.0, 7.5];
        y.resize(361, 10.0);
        let a = yaw_activity(&y, 10.0, 0.25);
        assert!(close(a.travel_deg_per_h, 10.0), "{a:?}");
        assert_eq!(a.reversals_per_h, 0.0);
        assert!(close(a.duty, 40.0 / 3600.0), "{a:?}");
    }

    #[test]
    fn a_sine_travels_four_amplitudes_and_reverses_twice_per_period() {
        // 5 deg amplitude, 600 s period, sampled every 10 s for 1 h: the extrema are sampled,
        // so travel is 6 periods x 4 x 5 = 120 deg/h and there are 12 reversals. Its top
        // speed (0.052 deg/s) is below the rate, so duty = travel / (rate x 1 h).
        let y: Vec<f64> = (0..=360)
            .map(|k| 5.0 * (2.0 * std::f64::consts::PI * k as f64 * 10.0 / 600.0).sin())
            .collect();
        let a = yaw_activity(&y, 10.0, 0.25);
        assert!(close(a.travel_deg_per_h, 120.0), "{a:?}");
        assert_eq!(a.reversals_per_h, 12.0);
        assert!(close(a.duty, 120.0 / 900.0), "{a:?}");
        assert!(!a.within_limits(), "120 deg/h is over the 90 deg/h limit");
        // Half an hour of it: the same rates.
        let h = yaw_activity(&y[..=180], 10.0, 0.25);
        assert!(close(h.travel_deg_per_h, 120.0) && h.reversals_per_h == 12.0);
    }

    #[test]
    fn a_hold_between_opposite_moves_is_one_reversal_and_jitter_is_none() {
        // Up, hold, down, hold, up over 5 steps of 720 s (1 h): two reversals.
        let a = yaw_activity(&[0.0, 1.0, 1.0, 0.0, 0.0, 2.0], 720.0, 0.25);
        assert!(close(a.travel_deg_per_h, 4.0));
        assert_eq!(a.reversals_per_h, 2.0);
        assert!(close(a.duty, (4.0 / 0.25) / 3600.0));
        // f32-rounding jitter below the threshold: no reversal, no duty.
        let j: Vec<f64> = (0..=100)
            .map(|k| 20.0 + if k % 2 == 0 { 2e-6 } else { -2e-6 })
            .collect();
        let b = yaw_activity(&j, 36.0, 0.25);
        assert_eq!(b.reversals_per_h, 0.0);
        assert_eq!(b.duty, 0.0);
        assert!(b.travel_deg_per_h < 1e-3);
    }

    #[test]
    fn the_summary_flags_exceedances_against_the_baseline() {
        let sine: Vec<f64> = (0..=360)
            .map(|k| 5.0 * (2.0 * std::f64::consts::PI * k as f64 / 60.0).sin())
            .collect();
        let held = vec![0.0; 361];
        let s = YawSummary::from_series(&[sine, held.clone()], &[held.clone(), held], 10.0, 0.25);
        assert!(close(s.hours, 1.0));
        assert_eq!(s.exceeding(), vec![0]);
        assert!(!s.turbines[0].agents_within_limits && s.turbines[1].agents_within_limits);
        assert_eq!(s.turbines[0].baseline, YawActivity::default());
        let (t, r) = s.agents_max().unwrap();
        assert!(close(t, 120.0) && r == 12.0);
        let md = s.markdown();
        assert!(
            md.contains("| 0 | **120.0 (over 90)** / 0.0 deg/h | 12.0 / 0.0 /h"),
            "{md}"
        );
        assert!(
            md.contains("| 1 | 0.0 / 0.0 deg/h") && md.contains("| **no** |"),
            "{md}"
        );
        assert_eq!(YawSummary::default().agents_max(), None);
        // summary.toml round trip.
        let text = toml::to_string(&s).unwrap();
        assert_eq!(toml::from_str::<YawSummary>(&text).unwrap(), s);
    }
}
