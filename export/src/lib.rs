//! wakesteer export: plain weight arrays + metadata -> a validated policy blob (format v2:
//! the header says what the blob is, [`BlobKind`], and carries the yaw dead band).
//!
//! The blob is checked with the runtime's own parser before it is returned, so a blob that
//! leaves this crate is one the turbine accepts. See `docs/blob-format.md` for the format.
//! [`write::encode_v1_unchecked`] still writes format v1, for compatibility tests only.

pub mod aligned;
pub mod read;
pub mod summary;
pub mod synthetic;
pub mod trace;
pub mod write;

pub use aligned::AlignedBytes;
pub use read::{single_turbine_blob, spec_of, with_yaw_deadband};
pub use summary::summary;
pub use wakesteer_runtime as runtime;
pub use wakesteer_runtime::blob::{ActionMode, BlobHeader, Provenance};
pub use wakesteer_runtime::{Activation, BlobKind, ObsRange, Policy, Source};
pub use write::{build_blob, encode_unchecked, encode_v1_unchecked, ExportError};

/// One dense layer as plain arrays: `weights` row-major `[outputs][inputs]`.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerSpec {
    /// Inputs.
    pub inputs: usize,
    /// Outputs.
    pub outputs: usize,
    /// Activation after the affine map.
    pub activation: Activation,
    /// `outputs * inputs` weights, row-major.
    pub weights: Vec<f32>,
    /// `outputs` biases.
    pub bias: Vec<f32>,
}

/// One turbine's actor.
#[derive(Clone, Debug, PartialEq)]
pub struct ActorSpec {
    /// Turbine index.
    pub turbine: u8,
    /// Layers, input first.
    pub layers: Vec<LayerSpec>,
}

/// Everything a blob holds.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicySpec {
    /// Controller settings, scaling, provenance.
    pub header: BlobHeader,
    /// Actors, one per controlled turbine.
    pub actors: Vec<ActorSpec>,
}

/// The paper's controller settings: a yaw policy, 10 s interval, setpoint mode, +-30 deg,
/// 0.25 deg/s, no yaw dead band (0 deg: the paper has none), and wakesteer's default
/// observation scaling and sensor validity ranges. Set `yaw_deadband_deg` (and `kind`,
/// `input_dim` for another kind of network) on the result.
pub fn paper_header(n_turbines: u8, window_len: u16, provenance: Provenance) -> BlobHeader {
    let ws = ObsRange { lo: 0.0, hi: 25.0 };
    let wd = ObsRange { lo: 0.0, hi: 360.0 };
    let yaw = ObsRange {
        lo: -30.0,
        hi: 30.0,
    };
    BlobHeader {
        kind: BlobKind::YawPolicy,
        n_turbines,
        input_dim: wakesteer_runtime::blob::POLICY_INPUT_DIM,
        control_interval_s: 10.0,
        action_mode: ActionMode::Setpoint as u8,
        yaw_min_deg: -30.0,
        yaw_max_deg: 30.0,
        yaw_rate_deg_s: 0.25,
        yaw_deadband_deg: 0.0,
        window_len,
        obs_ranges: [ws, ws, wd, wd, yaw, yaw],
        ws_valid_min_ms: 0.0,
        ws_valid_max_ms: 60.0,
        yaw_valid_abs_max_deg: 90.0,
        provenance,
    }
}

/// FNV-1a, 64 bit: the config hash stored in provenance.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}
