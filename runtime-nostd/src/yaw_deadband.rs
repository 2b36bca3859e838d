//! Yaw dead band with hysteresis: the one decision, shared by the turbine's controller and
//! the training environment, of whether the yaw drive moves this control interval.
//!
//! Why: a policy's target jitters from interval to interval (its observation is noisy), and
//! a yaw drive that follows every small change reverses direction often ("chatter"), which
//! wears the yaw bearing, brakes and motors for almost no power gain; the study's learned
//! policies reverse about 1,000 times per hour over three turbines (README). Turbine yaw
//! controllers therefore yaw only once the error exceeds a dead band, and then keep yawing
//! until the error is gone: ROSCO's yaw controller (NREL's reference open-source
//! controller) does this with a yaw-error tolerance and a `yawing` state. Here the "error"
//! is the policy's yaw-offset target minus the current command:
//!
//! - not yawing: hold the command while `|target - command| <= band`; once the difference
//!   exceeds the band, start yawing;
//! - yawing: chase the (current, possibly changing) target at the rate limit, whatever the
//!   band, until the command reaches it ([`REACHED_TOL_DEG`]), then stop yawing.
//!
//! The hysteresis (start beyond the band, stop only at the target) is what removes chatter:
//! a band without it would stop the drive at the edge of the band, where the next small
//! change starts it again.
//!
//! With band 0 the type is transparent: [`YawDeadBand::target`] returns the target
//! unchanged, so commands are bit for bit those of a runtime without a dead band (and a
//! format-v1 blob, read with band 0, commands what it always did).
//!
//! The controller feeds it the target from the action and its last command, and tells it
//! where the rate- and range-limited step ended; the environment does the same with the
//! setpoint it hands the simulator's yaw actuator and the yaw the actuator reached, so
//! training and the turbine make the same decisions.

/// A command within this distance of the target (deg) has reached it, so yawing stops.
///
/// Why not `==`: the last rate-limited step computes `command + (target - command)` in f32
/// (and the simulator's actuator moves in f64 sub-steps), which can miss the target by an
/// ulp (8e-6 deg at 90 deg); 1e-4 deg is far below any yaw drive's resolution.
pub const REACHED_TOL_DEG: f32 = 1e-4;

/// Dead band with hysteresis on the yaw target (state: whether the drive is yawing).
///
/// # Examples
///
/// ```
/// use wakesteer_runtime::YawDeadBand;
///
/// let mut db = YawDeadBand::default();
/// // Not yawing, target 1.5 deg from the command, band 2 deg: hold.
/// assert_eq!(db.target(1.5, 0.0, 2.0), 0.0);
/// // 3 deg beyond the command: start yawing toward it ...
/// assert_eq!(db.target(3.0, 0.0, 2.0), 3.0);
/// db.reached(2.5, 3.0); // ... the rate limit stopped the drive at 2.5 deg
/// assert!(db.is_yawing());
/// // ... and keep chasing it even inside the band, until the command reaches it.
/// assert_eq!(db.target(3.2, 2.5, 2.0), 3.2);
/// db.reached(3.2, 3.2);
/// assert!(!db.is_yawing());
/// // Band 0: the target, unchanged.
/// assert_eq!(YawDeadBand::default().target(0.1, 0.0, 0.0), 0.1);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct YawDeadBand {
    yawing: bool,
}

impl YawDeadBand {
    /// The target the yaw drive should chase this interval: `current_deg` (hold) while not
    /// yawing and `|target_deg - current_deg| <= band_deg`; otherwise `target_deg` (and
    /// yawing until [`YawDeadBand::reached`] says the command got there).
    ///
    /// `band_deg <= 0` (or NaN) is no dead band: `target_deg` is returned unchanged and the
    /// state is not touched. A NaN target inside a positive band holds the command (the
    /// comparison is false), the safe choice; the controller never passes one.
    #[inline]
    pub fn target(&mut self, target_deg: f32, current_deg: f32, band_deg: f32) -> f32 {
        if band_deg.is_nan() || band_deg <= 0.0 {
            return target_deg;
        }
        if !self.yawing {
            let diff = target_deg - current_deg;
            if diff > band_deg || diff < -band_deg {
                self.yawing = true;
            } else {
                return current_deg;
            }
        }
        target_deg
    }

    /// Tell it where the drive ended the interval (`command_deg`) and what it chased
    /// (`target_deg`, as returned by [`YawDeadBand::target`]): yawing stops once the command
    /// is within [`REACHED_TOL_DEG`] of the target. A target beyond the yaw range is never
    /// reached, so the drive keeps yawing (held at the range limit) until the target moves
    /// back; that is the rate-limited chase the band allows, not a reversal.
    #[inline]
    pub fn reached(&mut self, command_deg: f32, target_deg: f32) {
        let diff = target_deg - command_deg;
        if (-REACHED_TOL_DEG..=REACHED_TOL_DEG).contains(&diff) {
            self.yawing = false;
        }
    }

    /// Forget the state (not yawing): at a controller or environment reset, and when a fault
    /// takes over the yaw path.
    #[inline]
    pub fn reset(&mut self) {
        self.yawing = false;
    }

    /// True while the drive is chasing a target that left the band.
    #[inline]
    pub fn is_yawing(&self) -> bool {
        self.yawing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_zero_returns_every_target_unchanged_bit_for_bit() {
        let mut db = YawDeadBand::default();
        for &t in &[0.0f32, -0.0, 1e-30, -2.5, 30.0, f32::NAN, f32::INFINITY] {
            for &c in &[0.0f32, -0.0, 2.5, -30.0] {
                let got = db.target(t, c, 0.0);
                assert!(got.to_bits() == t.to_bits(), "{t} from {c}: {got}");
                db.reached(c, got);
                assert!(!db.is_yawing());
            }
        }
        assert_eq!(db.target(4.0, 0.0, -1.0), 4.0, "negative band is none");
        assert_eq!(db.target(4.0, 0.0, f32::NAN), 4.0, "NaN band is none");
    }

    #[test]
    fn holds_inside_the_band_and_starts_only_beyond_it() {
        let mut db = YawDeadBand::default();
        assert_eq!(db.target(2.0, 0.0, 2.0), 0.0, "on the edge: hold");
        assert_eq!(db.target(-2.0, 0.0, 2.0), 0.0);
        assert!(!db.is_yawing());
        assert_eq!(db.target(-2.01, 0.0, 2.0), -2.01);
        assert!(db.is_yawing());
        db.reset();
        assert_eq!(db.target(f32::NAN, 0.0, 2.0), 0.0, "NaN target: hold");
        assert!(!db.is_yawing());
    }

    #[test]
    fn yawing_stops_at_the_target_not_at_the_band_edge() {
        let mut db = YawDeadBand::default();
        assert_eq!(db.target(6.0, 0.0, 1.0), 6.0);
        db.reached(2.5, 6.0);
        assert_eq!(
            db.target(5.0, 2.5, 1.0),
            5.0,
            "changed target, still chased"
        );
        db.reached(4.0, 5.0);
        assert!(
            db.is_yawing(),
            "rate-limited short of the target: still yawing"
        );
        db.reached(4.99995, 5.0);
        assert!(!db.is_yawing(), "within the tolerance");
        assert_eq!(db.target(5.9, 5.0, 1.0), 5.0, "hold again");
        db.target(9.0, 5.0, 1.0);
        db.reset();
        assert!(!db.is_yawing());
    }
}
