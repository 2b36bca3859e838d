//! Why a blob was rejected: one [`BlobError`] variant per check, each naming what it found.

use super::*;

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
