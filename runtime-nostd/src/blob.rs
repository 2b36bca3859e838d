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

/// [`Provenance`] on the wire (both versions): the source as its code.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProvenanceWire {
    /// [`Source`] code.
    pub source: u8,
    /// See [`Provenance::config_hash`].
    pub config_hash: u64,
    /// See [`Provenance::seed`].
    pub seed: u64,
    /// See [`Provenance::train_steps`].
    pub train_steps: u64,
    /// See [`Provenance::delta_max_pct`].
    pub delta_max_pct: Option<f32>,
}

/// The format-v1 header on the wire, fields in wire order (see [`BlobHeader`] for each).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct HeaderV1 {
    pub n_turbines: u8,
    pub input_dim: u8,
    pub control_interval_s: f32,
    pub action_mode: u8,
    pub yaw_min_deg: f32,
    pub yaw_max_deg: f32,
    pub yaw_rate_deg_s: f32,
    pub window_len: u16,
    pub obs_ranges: [ObsRange; OBS_DIM],
    pub ws_valid_min_ms: f32,
    pub ws_valid_max_ms: f32,
    pub yaw_valid_abs_max_deg: f32,
    pub provenance: ProvenanceWire,
}

/// The format-v2 header on the wire, fields in wire order: the kind code first, the dead
/// band after the yaw rate, otherwise v1's (see [`BlobHeader`] for each).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct HeaderV2 {
    pub kind: u8,
    pub n_turbines: u8,
    pub input_dim: u8,
    pub control_interval_s: f32,
    pub action_mode: u8,
    pub yaw_min_deg: f32,
    pub yaw_max_deg: f32,
    pub yaw_rate_deg_s: f32,
    pub yaw_deadband_deg: f32,
    pub window_len: u16,
    pub obs_ranges: [ObsRange; OBS_DIM],
    pub ws_valid_min_ms: f32,
    pub ws_valid_max_ms: f32,
    pub yaw_valid_abs_max_deg: f32,
    pub provenance: ProvenanceWire,
}

impl ProvenanceWire {
    fn of(p: &Provenance) -> Self {
        ProvenanceWire {
            source: p.source.code(),
            config_hash: p.config_hash,
            seed: p.seed,
            train_steps: p.train_steps,
            delta_max_pct: p.delta_max_pct,
        }
    }

    fn decode(&self) -> Result<Provenance, BlobError> {
        Ok(Provenance {
            source: Source::from_code(self.source).ok_or(BlobError::UnknownSource(self.source))?,
            config_hash: self.config_hash,
            seed: self.seed,
            train_steps: self.train_steps,
            delta_max_pct: self.delta_max_pct,
        })
    }
}

impl HeaderV2 {
    /// The wire form of `h` (what the writer encodes).
    pub fn of(h: &BlobHeader) -> Self {
        HeaderV2 {
            kind: h.kind.code(),
            n_turbines: h.n_turbines,
            input_dim: h.input_dim,
            control_interval_s: h.control_interval_s,
            action_mode: h.action_mode,
            yaw_min_deg: h.yaw_min_deg,
            yaw_max_deg: h.yaw_max_deg,
            yaw_rate_deg_s: h.yaw_rate_deg_s,
            yaw_deadband_deg: h.yaw_deadband_deg,
            window_len: h.window_len,
            obs_ranges: h.obs_ranges,
            ws_valid_min_ms: h.ws_valid_min_ms,
            ws_valid_max_ms: h.ws_valid_max_ms,
            yaw_valid_abs_max_deg: h.yaw_valid_abs_max_deg,
            provenance: ProvenanceWire::of(&h.provenance),
        }
    }

    /// Typed header; an unknown kind or source code is an error.
    pub fn decode(&self) -> Result<BlobHeader, BlobError> {
        Ok(BlobHeader {
            kind: BlobKind::from_code(self.kind).ok_or(BlobError::UnknownKind(self.kind))?,
            n_turbines: self.n_turbines,
            input_dim: self.input_dim,
            control_interval_s: self.control_interval_s,
            action_mode: self.action_mode,
            yaw_min_deg: self.yaw_min_deg,
            yaw_max_deg: self.yaw_max_deg,
            yaw_rate_deg_s: self.yaw_rate_deg_s,
            yaw_deadband_deg: self.yaw_deadband_deg,
            window_len: self.window_len,
            obs_ranges: self.obs_ranges,
            ws_valid_min_ms: self.ws_valid_min_ms,
            ws_valid_max_ms: self.ws_valid_max_ms,
            yaw_valid_abs_max_deg: self.yaw_valid_abs_max_deg,
            provenance: self.provenance.decode()?,
        })
    }
}

impl HeaderV1 {
    /// The v1 wire form of `h`, if v1 can say it: dead band 0 and the kind a v1 reader
    /// infers from `input_dim` (for compatibility tests; writers emit v2).
    pub fn of(h: &BlobHeader) -> Option<Self> {
        if h.yaw_deadband_deg != 0.0 || BlobKind::infer_v1(h.input_dim) != h.kind {
            return None;
        }
        Some(HeaderV1 {
            n_turbines: h.n_turbines,
            input_dim: h.input_dim,
            control_interval_s: h.control_interval_s,
            action_mode: h.action_mode,
            yaw_min_deg: h.yaw_min_deg,
            yaw_max_deg: h.yaw_max_deg,
            yaw_rate_deg_s: h.yaw_rate_deg_s,
            window_len: h.window_len,
            obs_ranges: h.obs_ranges,
            ws_valid_min_ms: h.ws_valid_min_ms,
            ws_valid_max_ms: h.ws_valid_max_ms,
            yaw_valid_abs_max_deg: h.yaw_valid_abs_max_deg,
            provenance: ProvenanceWire::of(&h.provenance),
        })
    }

    /// Typed header: kind inferred from `input_dim`, dead band 0; an unknown source code is
    /// an error.
    pub fn decode(&self) -> Result<BlobHeader, BlobError> {
        Ok(BlobHeader {
            kind: BlobKind::infer_v1(self.input_dim),
            n_turbines: self.n_turbines,
            input_dim: self.input_dim,
            control_interval_s: self.control_interval_s,
            action_mode: self.action_mode,
            yaw_min_deg: self.yaw_min_deg,
            yaw_max_deg: self.yaw_max_deg,
            yaw_rate_deg_s: self.yaw_rate_deg_s,
            yaw_deadband_deg: 0.0,
            window_len: self.window_len,
            obs_ranges: self.obs_ranges,
            ws_valid_min_ms: self.ws_valid_min_ms,
            ws_valid_max_ms: self.ws_valid_max_ms,
            yaw_valid_abs_max_deg: self.yaw_valid_abs_max_deg,
            provenance: self.provenance.decode()?,
        })
    }
}

/// Per-actor record preceding its layers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActorRecord {
    /// Turbine index.
    pub turbine: u8,
    /// Number of layer records that follow.
    pub n_layers: u32,
}

/// One dense layer on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerRecord<'a> {
    /// Inputs of the layer.
    pub inputs: u16,
    /// Outputs of the layer.
    pub outputs: u16,
    /// Wire code of [`Activation`].
    pub activation: u8,
    /// 0-3 zero bytes that align `params` to 4 bytes from the blob start.
    #[serde(borrow)]
    pub pad: &'a [u8],
    /// `outputs x inputs` weights (row-major) then `outputs` biases, f32 little-endian.
    #[serde(borrow)]
    pub params: &'a [u8],
}

/// Why a blob was rejected.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum BlobError {
    /// Fewer bytes than the preamble's total length (or than a preamble plus trailer).
    Truncated {
        /// Bytes the blob says it has (or the minimum).
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// More bytes than the preamble's total length.
    TrailingBytes {
        /// Extra bytes after the trailer.
        extra: usize,
    },
    /// Not a wakesteer policy blob.
    BadMagic([u8; 4]),
    /// A format version this runtime does not read.
    UnsupportedVersion(u16),
    /// Reserved flag bits set.
    UnsupportedFlags(u16),
    /// The CRC-32 trailer does not match the contents.
    ChecksumMismatch {
        /// CRC stored in the trailer.
        stored: u32,
        /// CRC of the bytes.
        computed: u32,
    },
    /// The postcard body could not be decoded.
    Decode(postcard::Error),
    /// Body bytes left over after the last actor.
    BodyTrailingBytes(usize),
    /// A header field is out of its valid range.
    BadHeader(&'static str),
    /// Unknown action mode code.
    UnknownActionMode(u8),
    /// Unknown activation code.
    UnknownActivation {
        /// Actor position in the blob.
        actor: usize,
        /// Layer position in the actor.
        layer: usize,
        /// The code found.
        code: u8,
    },
    /// Layer shapes do not chain, or parameter bytes do not match the shape.
    InconsistentShape {
        /// Actor position in the blob.
        actor: usize,
        /// Layer position in the actor.
        layer: usize,
        /// What is wrong.
        what: &'static str,
    },
    /// The network (or blob) is larger than this runtime was compiled for.
    CapacityExceeded {
        /// Which limit.
        what: &'static str,
        /// Value found.
        value: usize,
        /// Compiled maximum.
        max: usize,
    },
    /// A weight or bias is NaN or infinite.
    NonFiniteWeight {
        /// Actor position in the blob.
        actor: usize,
        /// Layer position in the actor.
        layer: usize,
        /// Index into the layer's params (weights first, then biases).
        index: usize,
    },
    /// Parameters do not start on a 4-byte boundary in memory (place the blob 4-byte aligned).
    Misaligned {
        /// Byte offset of the parameters in the blob.
        offset: usize,
    },
    /// An actor names a turbine index outside the farm.
    UnknownTurbine {
        /// The index found.
        turbine: u8,
        /// Turbines in the farm.
        n_turbines: u8,
    },
    /// Two actors name the same turbine.
    DuplicateTurbine(u8),
    /// Unknown [`BlobKind`] code (v2 header).
    UnknownKind(u8),
    /// Unknown provenance [`Source`] code.
    UnknownSource(u8),
}

impl core::error::Error for BlobError {}

impl fmt::Display for BlobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BlobError::Truncated { needed, got } => {
                write!(f, "truncated blob: {got} bytes, expected {needed}")
            }
            BlobError::TrailingBytes { extra } => write!(f, "{extra} trailing bytes after the blob"),
            BlobError::BadMagic(m) => write!(f, "bad magic {m:02x?} (not a wakesteer policy blob)"),
            BlobError::UnsupportedVersion(v) => {
                write!(f, "unsupported format version {v} (this runtime reads {FORMAT_V1} and {FORMAT_V2})")
            }
            BlobError::UnsupportedFlags(x) => write!(f, "unsupported flags 0x{x:04x}"),
            BlobError::ChecksumMismatch { stored, computed } => write!(
                f,
                "checksum mismatch: stored 0x{stored:08x}, computed 0x{computed:08x} (corrupt blob)"
            ),
            BlobError::Decode(e) => write!(f, "malformed body: {e:?}"),
            BlobError::BodyTrailingBytes(n) => write!(f, "{n} unparsed bytes after the last actor"),
            BlobError::BadHeader(w) => write!(f, "bad header: {w}"),
            BlobError::UnknownActionMode(c) => write!(f, "unknown action mode {c}"),
            BlobError::UnknownActivation { actor, layer, code } => {
                write!(f, "actor {actor} layer {layer}: unknown activation {code}")
            }
            BlobError::InconsistentShape { actor, layer, what } => {
                write!(f, "actor {actor} layer {layer}: inconsistent shape: {what}")
            }
            BlobError::CapacityExceeded { what, value, max } => {
                write!(f, "{what} = {value} exceeds the compiled capacity {max}")
            }
            BlobError::NonFiniteWeight { actor, layer, index } => {
                write!(f, "actor {actor} layer {layer}: parameter {index} is not finite")
            }
            BlobError::Misaligned { offset } => write!(
                f,
                "parameters at offset {offset} are not 4-byte aligned in memory (align the blob to 4 bytes)"
            ),
            BlobError::UnknownTurbine { turbine, n_turbines } => {
                write!(f, "actor for turbine {turbine}, but the farm has {n_turbines} turbines")
            }
            BlobError::DuplicateTurbine(t) => write!(f, "two actors for turbine {t}"),
            BlobError::UnknownKind(c) => write!(f, "unknown blob kind {c}"),
            BlobError::UnknownSource(c) => write!(f, "unknown provenance source {c}"),
        }
    }
}

/// A validated policy: header plus actors whose weights borrow the blob bytes.
#[derive(Clone, Debug)]
pub struct Policy<'a> {
    version: u16,
    header: BlobHeader,
    actors: heapless::Vec<ActorView<'a>, MAX_ACTORS>,
}

fn le_u16(b: &[u8], at: usize) -> u16 {
    match b.get(at..at + 2) {
        Some(&[x0, x1]) => u16::from_le_bytes([x0, x1]),
        _ => 0,
    }
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    match b.get(at..at + 4) {
        Some(&[x0, x1, x2, x3]) => u32::from_le_bytes([x0, x1, x2, x3]),
        _ => 0,
    }
}

fn finite_range(lo: f32, hi: f32) -> bool {
    lo.is_finite() && hi.is_finite() && lo < hi
}

fn check_header(h: &BlobHeader) -> Result<(), BlobError> {
    if ActionMode::from_code(h.action_mode).is_none() {
        return Err(BlobError::UnknownActionMode(h.action_mode));
    }
    if h.n_turbines == 0 {
        return Err(BlobError::BadHeader("n_turbines is 0"));
    }
    if h.input_dim == 0 {
        return Err(BlobError::BadHeader("input_dim is 0"));
    }
    if !(h.control_interval_s.is_finite() && h.control_interval_s > 0.0) {
        return Err(BlobError::BadHeader(
            "control_interval_s must be finite and > 0",
        ));
    }
    if !(h.yaw_rate_deg_s.is_finite() && h.yaw_rate_deg_s > 0.0) {
        return Err(BlobError::BadHeader(
            "yaw_rate_deg_s must be finite and > 0",
        ));
    }
    if !finite_range(h.yaw_min_deg, h.yaw_max_deg) {
        return Err(BlobError::BadHeader(
            "need finite yaw_min_deg < yaw_max_deg",
        ));
    }
    if !(h.yaw_deadband_deg.is_finite() && h.yaw_deadband_deg >= 0.0) {
        return Err(BlobError::BadHeader(
            "yaw_deadband_deg must be finite and >= 0",
        ));
    }
    // A band no target change can leave would freeze the yaw drive for good.
    let widest_change = match h.mode() {
        ActionMode::Setpoint => h.yaw_max_deg - h.yaw_min_deg,
        ActionMode::YawChange => h.yaw_rate_deg_s * h.control_interval_s,
    };
    if h.yaw_deadband_deg > 0.0 && h.yaw_deadband_deg >= widest_change {
        return Err(BlobError::BadHeader(
            "yaw_deadband_deg must be below the largest target change (yaw range, or rate x interval in yaw-change mode)",
        ));
    }
    if h.kind == BlobKind::YawPolicy && h.input_dim != POLICY_INPUT_DIM {
        return Err(BlobError::BadHeader(
            "a yaw policy's networks take the 6-feature observation (input_dim 6)",
        ));
    }
    if h.window_len == 0 {
        return Err(BlobError::BadHeader("window_len is 0"));
    }
    if h.window_len as usize > MAX_WINDOW {
        return Err(BlobError::CapacityExceeded {
            what: "window_len",
            value: h.window_len as usize,
            max: MAX_WINDOW,
        });
    }
    if !h.obs_ranges.iter().all(|r| finite_range(r.lo, r.hi)) {
        return Err(BlobError::BadHeader(
            "observation ranges need finite lo < hi",
        ));
    }
    if !finite_range(h.ws_valid_min_ms, h.ws_valid_max_ms) {
        return Err(BlobError::BadHeader(
            "need finite ws_valid_min_ms < ws_valid_max_ms",
        ));
    }
    if !(h.yaw_valid_abs_max_deg.is_finite() && h.yaw_valid_abs_max_deg > 0.0) {
        return Err(BlobError::BadHeader(
            "yaw_valid_abs_max_deg must be finite and > 0",
        ));
    }
    if let Some(d) = h.provenance.delta_max_pct {
        if !d.is_finite() {
            return Err(BlobError::BadHeader("delta_max_pct must be finite"));
        }
    }
    Ok(())
}

impl<'a> Policy<'a> {
    /// Parse and validate a blob in place. Weights are not copied: they stay where `bytes`
    /// lives (flash on the turbine). `bytes` must be 4-byte aligned.
    ///
    /// # Examples
    ///
    /// Anything that is not a valid blob is a typed error, never a panic:
    ///
    /// ```
    /// use wakesteer_runtime::{BlobError, Policy};
    ///
    /// let words = [0u32; 16]; // 4-byte aligned, but not a blob
    /// let bytes: &[u8] = bytemuck::cast_slice(&words);
    /// assert!(matches!(Policy::from_bytes(bytes), Err(BlobError::BadMagic(_))));
    /// assert!(matches!(Policy::from_bytes(&bytes[..3]), Err(BlobError::Truncated { .. })));
    /// ```
    pub fn from_bytes(bytes: &'a [u8]) -> Result<Policy<'a>, BlobError> {
        let got = bytes.len();
        if got < PREAMBLE_LEN + TRAILER_LEN {
            return Err(BlobError::Truncated {
                needed: PREAMBLE_LEN + TRAILER_LEN,
                got,
            });
        }
        let magic = match bytes.get(0..4) {
            Some(&[a, b, c, d]) => [a, b, c, d],
            _ => [0; 4],
        };
        if magic != MAGIC {
            return Err(BlobError::BadMagic(magic));
        }
        let version = le_u16(bytes, 4);
        if version != FORMAT_V1 && version != FORMAT_V2 {
            return Err(BlobError::UnsupportedVersion(version));
        }
        let flags = le_u16(bytes, 6);
        if flags != 0 {
            return Err(BlobError::UnsupportedFlags(flags));
        }
        let total = le_u32(bytes, 8) as usize;
        if total < PREAMBLE_LEN + TRAILER_LEN || got < total {
            return Err(BlobError::Truncated {
                needed: total.max(PREAMBLE_LEN + TRAILER_LEN),
                got,
            });
        }
        if got > total {
            return Err(BlobError::TrailingBytes { extra: got - total });
        }
        let crc_at = total - TRAILER_LEN;
        let stored = le_u32(bytes, crc_at);
        let covered = bytes.get(..crc_at).unwrap_or(&[]);
        let computed = CRC32.checksum(covered);
        if stored != computed {
            return Err(BlobError::ChecksumMismatch { stored, computed });
        }
        let body = covered.get(PREAMBLE_LEN..).unwrap_or(&[]);
        Self::parse_body(version, bytes, body)
    }

    fn parse_body(version: u16, blob: &'a [u8], body: &'a [u8]) -> Result<Policy<'a>, BlobError> {
        let (header, rest) = if version == FORMAT_V1 {
            let (h, rest) =
                postcard::take_from_bytes::<HeaderV1>(body).map_err(BlobError::Decode)?;
            (h.decode()?, rest)
        } else {
            let (h, rest) =
                postcard::take_from_bytes::<HeaderV2>(body).map_err(BlobError::Decode)?;
            (h.decode()?, rest)
        };
        check_header(&header)?;
        let (n_actors, mut rest) =
            postcard::take_from_bytes::<u32>(rest).map_err(BlobError::Decode)?;
        let n_actors = n_actors as usize;
        if n_actors == 0 {
            return Err(BlobError::BadHeader("blob holds no actor"));
        }
        if n_actors > MAX_ACTORS {
            return Err(BlobError::CapacityExceeded {
                what: "actors",
                value: n_actors,
                max: MAX_ACTORS,
            });
        }
        let base = blob.as_ptr() as usize;
        let mut actors: heapless::Vec<ActorView<'a>, MAX_ACTORS> = heapless::Vec::new();
        for ai in 0..n_actors {
            let (rec, r) =
                postcard::take_from_bytes::<ActorRecord>(rest).map_err(BlobError::Decode)?;
            rest = r;
            if rec.turbine >= header.n_turbines {
                return Err(BlobError::UnknownTurbine {
                    turbine: rec.turbine,
                    n_turbines: header.n_turbines,
                });
            }
            if actors.iter().any(|a| a.turbine == rec.turbine) {
                return Err(BlobError::DuplicateTurbine(rec.turbine));
            }
            let n_layers = rec.n_layers as usize;
            if n_layers == 0 {
                return Err(BlobError::InconsistentShape {
                    actor: ai,
                    layer: 0,
                    what: "actor has no layer",
                });
            }
            if n_layers > MAX_LAYERS {
                return Err(BlobError::CapacityExceeded {
                    what: "layers",
                    value: n_layers,
                    max: MAX_LAYERS,
                });
            }
            let mut layers: heapless::Vec<LayerView<'a>, MAX_LAYERS> = heapless::Vec::new();
            let mut expect_inputs = header.input_dim as usize;
            for li in 0..n_layers {
                let (lr, r) = postcard::take_from_bytes::<LayerRecord<'a>>(rest)
                    .map_err(BlobError::Decode)?;
                rest = r;
                let layer = Self::check_layer(base, ai, li, &lr, expect_inputs)?;
                expect_inputs = layer.outputs;
                // Cannot fail: n_layers <= MAX_LAYERS was checked above.
                let _ = layers.push(layer);
            }
            if expect_inputs != 1 {
                return Err(BlobError::InconsistentShape {
                    actor: ai,
                    layer: n_layers - 1,
                    what: "last layer must have exactly 1 output (the yaw action)",
                });
            }
            let _ = actors.push(ActorView {
                turbine: rec.turbine,
                layers,
            });
        }
        if !rest.is_empty() {
            return Err(BlobError::BodyTrailingBytes(rest.len()));
        }
        Ok(Policy {
            version,
            header,
            actors,
        })
    }

    fn check_layer(
        base: usize,
        actor: usize,
        layer: usize,
        lr: &LayerRecord<'a>,
        expect_inputs: usize,
    ) -> Result<LayerView<'a>, BlobError> {
        let activation = match lr.activation {
            0 => Activation::Identity,
            1 => Activation::Relu,
            2 => Activation::Tanh,
            code => return Err(BlobError::UnknownActivation { actor, layer, code }),
        };
        let (inputs, outputs) = (lr.inputs as usize, lr.outputs as usize);
        if inputs > MAX_WIDTH || outputs > MAX_WIDTH {
            return Err(BlobError::CapacityExceeded {
                what: "layer width",
                value: inputs.max(outputs),
                max: MAX_WIDTH,
            });
        }
        if inputs != expect_inputs {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "inputs do not match the previous layer's outputs (or 6 observations)",
            });
        }
        if outputs == 0 {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "layer has no output",
            });
        }
        if lr.pad.len() > 3 || lr.pad.iter().any(|&b| b != 0) {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "padding must be 0-3 zero bytes",
            });
        }
        let n_w = inputs * outputs;
        if lr.params.len() != 4 * (n_w + outputs) {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "parameter bytes do not match inputs x outputs + outputs",
            });
        }
        let offset = (lr.params.as_ptr() as usize).wrapping_sub(base);
        let params: &'a [f32] =
            bytemuck::try_cast_slice(lr.params).map_err(|_| BlobError::Misaligned { offset })?;
        if let Some(index) = params.iter().position(|v| !v.is_finite()) {
            return Err(BlobError::NonFiniteWeight {
                actor,
                layer,
                index,
            });
        }
        let (weights, bias) = params.split_at(n_w.min(params.len()));
        Ok(LayerView {
            inputs,
            outputs,
            activation,
            weights,
            bias,
        })
    }

    /// The format version the blob was written in ([`FORMAT_V1`] or [`FORMAT_V2`]).
    pub fn format_version(&self) -> u16 {
        self.version
    }

    /// What the blob is (stored in v2, inferred for v1).
    pub fn kind(&self) -> BlobKind {
        self.header.kind
    }

    /// Controller settings shared by all actors.
    pub fn header(&self) -> &BlobHeader {
        &self.header
    }

    /// All actors, in blob order.
    pub fn actors(&self) -> &[ActorView<'a>] {
        &self.actors
    }

    /// The actor for `turbine`, if the blob has one.
    pub fn actor(&self, turbine: u8) -> Option<&ActorView<'a>> {
        self.actors.iter().find(|a| a.turbine == turbine)
    }
}
