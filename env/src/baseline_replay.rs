//! The greedy baseline farm, replayed: it holds yaw 0 whatever the agents do, and every
//! episode on a box starts from the same developed state (`episodes.rs`), so what it gives
//! at each control step of an episode (mean power, DEL estimates) is the same every time
//! that box is drawn again. The first episode on a box records it; later episodes on the
//! box read it instead of simulating a second farm, which is about 40 % of an environment
//! step. Nothing the environment returns changes (`env/tests/env.rs` checks every bit).
//!
//! Only [`crate::episodes::Episodes`] switches this on (the trainer asks it to); a
//! [`crate::FarmEnv`] made any other way simulates both farms as before.

use std::sync::Arc;

/// What the baseline farm gave at one control step.
#[derive(Clone, Debug, PartialEq)]
pub struct BaselineStep {
    /// Mean farm power over the interval, kW.
    pub power_kw: f64,
    /// Per turbine, the surrogate's DEL, kNm.
    pub surrogate_del_knm: Vec<f64>,
    /// Per turbine, the sliding-window rainflow DEL, kNm (when the loads are simulated).
    pub rainflow_del_knm: Option<Vec<f64>>,
}

/// The baseline farm of one episode on one box, control step by control step from the
/// episode's start.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BaselineTrack {
    /// One entry per control step.
    pub steps: Vec<BaselineStep>,
}

/// Whether an environment simulates its baseline farm, records it, or replays it.
#[derive(Clone, Debug, Default)]
pub(crate) enum BaselineMode {
    /// Simulate it (every environment not drawn by a replaying `Episodes`).
    #[default]
    Simulate,
    /// Simulate it and keep each step, from the episode's start.
    Record(BaselineTrack),
    /// Read each step from a recorded episode on the same box; `next` is the step to read.
    Replay {
        /// The recorded episode.
        track: Arc<BaselineTrack>,
        /// The next control step to read.
        next: usize,
    },
    /// A replay that cannot go on (the episode ran past the record, or it was reset): the
    /// next step is an error, never a made-up baseline.
    Ended,
}

impl BaselineMode {
    /// True when the baseline farm is not stepped (replaying, or ended).
    pub(crate) fn skips_the_farm(&self) -> bool {
        matches!(self, BaselineMode::Replay { .. } | BaselineMode::Ended)
    }
}
