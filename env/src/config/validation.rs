//! `[validation]`: which of a run's policies it exports, chosen on held-out validation boxes.
//!
//! A run's policy changes from episode to episode (the multiplier and the policy cycle
//! together), and its training estimate of Delta comes from boxes it has seen over and over.
//! With `validation.boxes > 0` the trainer keeps a snapshot of the deterministic policy every
//! `snapshot_every` environment steps, evaluates each on boxes that are neither training
//! boxes nor the study's, with the study's own protocol (through `runtime-nostd`, from the
//! developed flow at zero yaw, Delta by the sliding-window rainflow DEL), and exports the
//! snapshot that gains the most while staying within Delta_max on every validation box
//! (`trainer/src/validation.rs`, `docs/trainer.md`). The study's box stays unseen.

use super::is_default;
use serde::{Deserialize, Serialize};

/// Model selection on validation boxes (`[validation]`; off with `boxes = 0`, the default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValidationConfig {
    /// Validation boxes, seeds `box_seed ..`; 0 turns validation off (the run exports by
    /// `lagrangian.export`).
    pub boxes: usize,
    /// Seed of the first validation box: outside the training pool (`env.box_seed ..`,
    /// `env.box_pool` boxes) and away from the study's boxes (1000-1002 by default).
    pub box_seed: u64,
    /// Environment steps between two snapshots (from `sac.learning_starts`); the policy at
    /// the run's end, and with `lagrangian.export = "best_probe"` the best probe episode's,
    /// are candidates too.
    pub snapshot_every: usize,
    /// Length of each validation evaluation after the spin-up, s (the study's: 3000).
    pub duration_s: f64,
    /// Start of the analysis region, s (the study's: 1000).
    pub analysis_from_s: f64,
    /// A snapshot is feasible when its rainflow Delta stays within Delta_max over at least
    /// this fraction of the analysis region on every validation box (issue 18's 95 %).
    pub within_min: f64,
    /// A snapshot must also keep every turbine within the owner's yaw caps (90 deg/h travel,
    /// 12 direction reversals/h: `eval::activity`) on every validation box; when none does,
    /// the load limit alone decides.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub yaw_caps: bool,
    /// Keep this many percent points below Delta_max on the validation boxes (0: the limit
    /// itself): a margin for the spread of Delta between boxes under the same policy.
    #[serde(skip_serializing_if = "is_default")]
    pub delta_margin_pp: f64,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        ValidationConfig {
            boxes: 0,
            box_seed: 2000,
            snapshot_every: 10_000,
            duration_s: 3000.0,
            analysis_from_s: 1000.0,
            within_min: 0.95,
            yaw_caps: false,
            delta_margin_pp: 0.0,
        }
    }
}

impl ValidationConfig {
    /// Whether validation is on.
    pub fn enabled(&self) -> bool {
        self.boxes > 0
    }

    /// The validation boxes' seeds.
    pub fn box_seeds(&self) -> Vec<u64> {
        (0..self.boxes as u64).map(|k| self.box_seed + k).collect()
    }
}

impl super::Config {
    /// `[validation]`'s ranges, and its boxes outside the training pool.
    pub(super) fn validate_validation(&self) -> crate::error::Result<()> {
        use crate::error::Error;
        let v = &self.validation;
        if !v.enabled() {
            return Ok(());
        }
        let e = &self.env;
        let pool = e.box_seed..e.box_seed + e.box_pool as u64;
        let seeds = v.box_seed..v.box_seed + v.boxes as u64;
        if seeds.start < pool.end && pool.start < seeds.end {
            return Err(Error::Config(format!(
                "config: validation boxes {}..={} overlap the training pool {}..={} (env.box_seed, env.box_pool): a validation box must be unseen; set validation.box_seed to {} or above",
                seeds.start,
                seeds.end - 1,
                pool.start,
                pool.end - 1,
                pool.end.max(2000)
            )));
        }
        if v.snapshot_every == 0 {
            return Err(Error::Config(
                "config: validation.snapshot_every = 0: expected environment steps >= 1".into(),
            ));
        }
        if !(v.duration_s.is_finite()
            && v.analysis_from_s.is_finite()
            && v.analysis_from_s >= 0.0
            && v.duration_s > v.analysis_from_s)
        {
            return Err(Error::Config(format!(
                "config: validation.duration_s = {}, validation.analysis_from_s = {}: expected 0 <= analysis_from_s < duration_s",
                v.duration_s, v.analysis_from_s
            )));
        }
        if !(0.0..=1.0).contains(&v.within_min) {
            return Err(Error::Config(format!(
                "config: validation.within_min = {}: expected a fraction in [0, 1]",
                v.within_min
            )));
        }
        if !(v.delta_margin_pp.is_finite() && v.delta_margin_pp >= 0.0) {
            return Err(Error::Config(format!(
                "config: validation.delta_margin_pp = {}: expected a finite value >= 0",
                v.delta_margin_pp
            )));
        }
        Ok(())
    }
}
