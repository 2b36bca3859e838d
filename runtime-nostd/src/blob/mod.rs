//! Policy blob formats v1 and v2: schema types and the zero-copy, fully validating parser.
//!
//! Layout (field by field in `docs/blob-format.md`):
//! ```text
//! preamble  12 bytes  "WSPB", version u16 LE, flags u16 LE, total length u32 LE
//! body      postcard  header (HeaderV1 or HeaderV2), varint n_actors, per actor: turbine u8,
//!                     varint n_layers, per layer: LayerRecord (shape, activation, pad bytes,
//!                     f32 LE params)
//! trailer    4 bytes  CRC-32/ISO-HDLC of everything before it, u32 LE
//! ```
//! The writer pads each layer so its parameters start 4-byte aligned relative to the blob
//! start; with the blob itself 4-byte aligned, weights are viewed as `&[f32]` in place.
//!
//! v2 differs from v1 only in its header: a [`BlobKind`] byte first (so a reader knows what
//! the blob is before anything else) and `yaw_deadband_deg` after the yaw rate. Both
//! versions decode into the one in-memory [`BlobHeader`]; a v1 blob gets the kind its shapes
//! say ([`BlobKind::infer_v1`]) and dead band 0, so it runs exactly as before.

use crate::actor::{Activation, ActorView, LayerView};
use crate::kind::{BlobKind, Source};
use crate::observation::{ObsRange, OBS_DIM};

/// `input_dim` of a yaw policy.
pub const POLICY_INPUT_DIM: u8 = OBS_DIM as u8;
use crate::{MAX_ACTORS, MAX_LAYERS, MAX_WIDTH, MAX_WINDOW};
use core::fmt;
use serde::{Deserialize, Serialize};

mod error;
mod parse;
mod wire;

pub use error::BlobError;
pub use parse::Policy;
pub use wire::{ActorRecord, HeaderV1, HeaderV2, LayerRecord, ProvenanceWire};

/// First four bytes of every policy blob.
pub const MAGIC: [u8; 4] = *b"WSPB";
/// The format version writers emit, the newest this runtime reads ([`FORMAT_V2`]).
pub const FORMAT_VERSION: u16 = FORMAT_V2;
/// Format v1: no kind byte, no dead band (read for the blobs written before v2).
pub const FORMAT_V1: u16 = 1;
/// Format v2: v1 plus [`BlobKind`] and `yaw_deadband_deg` in the header.
pub const FORMAT_V2: u16 = 2;
/// Bytes before the postcard body.
pub const PREAMBLE_LEN: usize = 12;
/// Bytes of the CRC trailer.
pub const TRAILER_LEN: usize = 4;

/// The CRC used for the trailer (CRC-32/ISO-HDLC, as zlib and PNG use).
pub const CRC32: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// How the actor's output in [-1, 1] becomes a yaw-offset target (see
/// [`BlobHeader::yaw_target_deg`]). Serde names (`"setpoint"`, `"yaw_change"`) are what the
/// trainer's config uses; the blob stores the wire code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum ActionMode {
    /// Target = action mapped linearly onto [yaw_min, yaw_max] (the paper's default).
    Setpoint = 0,
    /// Target = current command + action x yaw rate x control interval.
    YawChange = 1,
}

impl ActionMode {
    /// Decode the wire value.
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(ActionMode::Setpoint),
            1 => Some(ActionMode::YawChange),
            _ => None,
        }
    }
}

/// Where the weights came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Provenance {
    /// Who made the weights (wire code: one byte, [`Source::code`]).
    pub source: Source,
    /// FNV-1a 64 hash of the training config text (0 for synthetic).
    pub config_hash: u64,
    /// Seed of the run (or of the synthetic weights).
    pub seed: u64,
    /// Environment steps the actors were trained for.
    pub train_steps: u64,
    /// The DEL-increase limit the run was trained with, percent; `None` = unconstrained.
    pub delta_max_pct: Option<f32>,
}

/// Controller settings and observation scaling shared by all actors of a blob, whatever
/// the format version it was read from (the wire layouts are [`HeaderV1`], [`HeaderV2`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlobHeader {
    /// What the blob is (v2: stored; v1: inferred from `input_dim`).
    pub kind: BlobKind,
    /// Number of turbines in the farm the policy was made for.
    pub n_turbines: u8,
    /// Inputs of each network's first layer: 6 for a yaw policy (the observation); other
    /// dense networks in this format (the DEL surrogate: 9) have their own.
    pub input_dim: u8,
    /// Control interval, s (paper: 10 s).
    pub control_interval_s: f32,
    /// Wire code of [`ActionMode`].
    pub action_mode: u8,
    /// Lowest yaw offset the controller may command, deg (paper: -30).
    pub yaw_min_deg: f32,
    /// Highest yaw offset the controller may command, deg (paper: +30).
    pub yaw_max_deg: f32,
    /// Yaw rate limit, deg/s (paper: 0.25).
    pub yaw_rate_deg_s: f32,
    /// Yaw dead band, deg (>= 0; 0 = none, and always 0 for a v1 blob): the command holds
    /// while the target stays within this of it, see [`crate::YawDeadBand`].
    pub yaw_deadband_deg: f32,
    /// Sliding-mean window, control steps.
    pub window_len: u16,
    /// Scaling of `[ws, mean ws, wd, mean wd, yaw, mean yaw]` onto [-1, 1].
    pub obs_ranges: [ObsRange; OBS_DIM],
    /// Wind speeds outside `[ws_valid_min_ms, ws_valid_max_ms]` are sensor faults.
    pub ws_valid_min_ms: f32,
    /// See `ws_valid_min_ms`.
    pub ws_valid_max_ms: f32,
    /// Measured yaw offsets with a larger magnitude are sensor faults, deg.
    pub yaw_valid_abs_max_deg: f32,
    /// Training provenance.
    pub provenance: Provenance,
}

impl BlobHeader {
    /// Decoded action mode (validated by the parser).
    pub fn mode(&self) -> ActionMode {
        ActionMode::from_code(self.action_mode).unwrap_or(ActionMode::Setpoint)
    }

    /// The yaw-offset target, deg, of an action `a` in [-1, 1] with the current command
    /// `command_deg`: the one mapping the controller and the training environment share.
    /// Setpoint: `a` mapped linearly onto [yaw_min, yaw_max]; yaw change: the command plus
    /// `a` times the largest step of one control interval. Rate and range limits come after.
    pub fn yaw_target_deg(&self, a: f32, command_deg: f32) -> f32 {
        match self.mode() {
            ActionMode::Setpoint => {
                let half = 0.5 * (self.yaw_max_deg - self.yaw_min_deg);
                let mid = 0.5 * (self.yaw_max_deg + self.yaw_min_deg);
                a * half + mid
            }
            ActionMode::YawChange => {
                command_deg + a * (self.yaw_rate_deg_s * self.control_interval_s)
            }
        }
    }
}
