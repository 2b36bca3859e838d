//! One turbine's yaw controller: SCADA sample in, rate- and range-limited yaw command out.
//!
//! Invariants of [`Controller::step`], whatever the input: the command is finite, inside
//! `[yaw_min_deg, yaw_max_deg]`, and moves by at most `yaw_rate_deg_s x control_interval_s`
//! from the previous command (up to one f32 rounding). Invalid samples never reach the
//! network: the command then moves toward zero offset at the rate limit, flagged
//! [`Status::SensorFault`], and normal control resumes with the next valid sample.
//!
//! Yaw path per interval: target from the action ([`BlobHeader::yaw_target_deg`]), the
//! header's dead band ([`YawDeadBand`]: hold, or chase the target), then the rate limit and
//! the yaw range. A fault bypasses the dead band: the safe state (zero offset) takes
//! precedence over chatter, so the command returns toward 0 at the rate limit as without a
//! band, and the dead band starts afresh (not yawing) when control resumes.

use crate::actor::ActorView;
use crate::blob::{BlobHeader, Policy, POLICY_INPUT_DIM};
use crate::kind::BlobKind;
use crate::observation::ObservationWindows;
use crate::yaw_deadband::YawDeadBand;

/// One SCADA sample per control interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScadaSample {
    /// Farm-global wind speed (mean of the turbines' nacelle anemometers), m/s.
    pub wind_speed_ms: f32,
    /// Farm-global wind direction (wrap-safe mean of the nacelle vanes), deg in [0, 360].
    pub wind_direction_deg: f32,
    /// This turbine's measured yaw offset from the wind direction, deg.
    pub yaw_offset_deg: f32,
}

/// What the controller did this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    /// Valid sample, full windows, network ran.
    Ok = 0,
    /// Valid sample, network ran, but the sliding windows are not full yet.
    WarmingUp = 1,
    /// Sample invalid (NaN, infinite, or out of physical range): returning toward 0 deg.
    SensorFault = 2,
    /// The network produced a non-finite action: returning toward 0 deg.
    NetworkFault = 3,
}

/// The controller's output for one control interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawCommand {
    /// Yaw-offset setpoint for the yaw drive, deg.
    pub yaw_offset_deg: f32,
    /// How it was obtained.
    pub status: Status,
    /// Raw actor output in [-1, 1] (0 when the network did not run).
    pub action: f32,
}

/// Why a controller could not be made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ControllerError {
    /// The blob has no actor for this turbine.
    UnknownTurbine(u8),
    /// The blob is not a yaw policy (a DEL surrogate, say), or its networks do not take
    /// the 6-feature observation the controller reads.
    NotAPolicy {
        /// The blob's kind.
        kind: BlobKind,
        /// The blob's input_dim.
        input_dim: u8,
    },
}

impl core::error::Error for ControllerError {}

impl core::fmt::Display for ControllerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControllerError::UnknownTurbine(t) => {
                write!(f, "the policy has no actor for turbine {t}")
            }
            ControllerError::NotAPolicy { kind, input_dim } => {
                write!(
                    f,
                    "not a yaw policy: the blob is a {kind:?} whose networks take {input_dim} inputs (a yaw policy takes 6)"
                )
            }
        }
    }
}

/// Controller state for one turbine. Holds no heap memory; `size_of` is the RAM it needs.
#[derive(Clone, Debug)]
pub struct Controller<'a> {
    actor: ActorView<'a>,
    header: BlobHeader,
    windows: ObservationWindows,
    command_deg: f32,
    deadband: YawDeadBand,
}

impl<'a> Controller<'a> {
    /// Controller for `turbine`, starting at zero yaw offset (clamped into the yaw range).
    /// Anything but a yaw policy of the 6-feature observation is refused
    /// ([`ControllerError::NotAPolicy`]) before the turbine is looked up.
    pub fn new(policy: &Policy<'a>, turbine: u8) -> Result<Self, ControllerError> {
        let h = policy.header();
        if h.kind != BlobKind::YawPolicy || h.input_dim != POLICY_INPUT_DIM {
            return Err(ControllerError::NotAPolicy {
                kind: h.kind,
                input_dim: h.input_dim,
            });
        }
        let actor = policy
            .actor(turbine)
            .ok_or(ControllerError::UnknownTurbine(turbine))?
            .clone();
        let header = *policy.header();
        let command_deg = clamp(0.0, header.yaw_min_deg, header.yaw_max_deg);
        Ok(Controller {
            actor,
            windows: ObservationWindows::new(header.window_len as usize),
            header,
            command_deg,
            deadband: YawDeadBand::default(),
        })
    }

    /// The last command, deg.
    pub fn command_deg(&self) -> f32 {
        self.command_deg
    }

    /// True while the dead band lets the drive chase a target (always false with band 0).
    pub fn is_yawing(&self) -> bool {
        self.deadband.is_yawing()
    }

    /// Back to the initial state (zero offset, empty windows, not yawing).
    pub fn reset(&mut self) {
        self.windows.clear();
        self.deadband.reset();
        self.command_deg = clamp(0.0, self.header.yaw_min_deg, self.header.yaw_max_deg);
    }

    fn sample_is_valid(&self, s: &ScadaSample) -> bool {
        let h = &self.header;
        // Comparisons are false for NaN, so NaN fails every check below.
        s.wind_speed_ms >= h.ws_valid_min_ms
            && s.wind_speed_ms <= h.ws_valid_max_ms
            && s.wind_direction_deg >= 0.0
            && s.wind_direction_deg <= 360.0
            && s.yaw_offset_deg >= -h.yaw_valid_abs_max_deg
            && s.yaw_offset_deg <= h.yaw_valid_abs_max_deg
    }

    /// One control interval.
    ///
    /// # Examples
    ///
    /// ```
    /// use wakesteer_runtime::{Controller, Policy, ScadaSample, Status};
    ///
    /// /// Turbine 0's commands over a SCADA trace (one sample per control interval).
    /// fn commands(policy: &Policy<'_>, trace: &[ScadaSample]) -> Option<f32> {
    ///     let mut ctrl = Controller::new(policy, 0).ok()?;
    ///     let mut last = None;
    ///     for s in trace {
    ///         let cmd = ctrl.step(s);
    ///         // Whatever the sample (NaN, out of range), the command is finite, inside the
    ///         // yaw range and rate-limited; the status says how it was made.
    ///         assert!(cmd.yaw_offset_deg.is_finite());
    ///         if cmd.status == Status::Ok {
    ///             last = Some(cmd.yaw_offset_deg);
    ///         }
    ///     }
    ///     last
    /// }
    /// # let _ = commands;
    /// ```
    pub fn step(&mut self, s: &ScadaSample) -> YawCommand {
        let h = &self.header;
        let max_step = h.yaw_rate_deg_s * h.control_interval_s;
        let (target, status, action) = if !self.sample_is_valid(s) {
            (0.0, Status::SensorFault, 0.0)
        } else {
            let raw = self
                .windows
                .push(s.wind_speed_ms, s.wind_direction_deg, s.yaw_offset_deg);
            let obs = ObservationWindows::scale(&raw, &h.obs_ranges);
            let a = self.actor.forward(&obs);
            if !a.is_finite() {
                (0.0, Status::NetworkFault, 0.0)
            } else {
                let a = clamp(a, -1.0, 1.0);
                let target = h.yaw_target_deg(a, self.command_deg);
                let status = if self.windows.is_full() {
                    Status::Ok
                } else {
                    Status::WarmingUp
                };
                (target, status, a)
            }
        };
        let faulted = matches!(status, Status::SensorFault | Status::NetworkFault);
        let chase = if faulted {
            self.deadband.reset();
            target
        } else {
            self.deadband
                .target(target, self.command_deg, h.yaw_deadband_deg)
        };
        let delta = clamp(chase - self.command_deg, -max_step, max_step);
        self.command_deg = clamp(self.command_deg + delta, h.yaw_min_deg, h.yaw_max_deg);
        if !faulted {
            self.deadband.reached(self.command_deg, chase);
        }
        YawCommand {
            yaw_offset_deg: self.command_deg,
            status,
            action,
        }
    }
}

/// NaN-free clamp (`lo <= hi` finite): a NaN `x` maps to `lo`.
#[inline]
fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x > hi {
        hi
    } else if x >= lo {
        x
    } else {
        lo
    }
}
