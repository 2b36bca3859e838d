//! The C ABI's result codes: what every `wakesteer_*` function returns, how each runtime
//! error maps onto one, and their names as NUL-terminated C strings.
//!
//! Codes are stable wire values (`WAKESTEER_ABI_VERSION` 1): 0 is success, 1-9 misuse of
//! the API (pointers, storage), 10-39 a refused blob (one code per `BlobError` variant),
//! 40-49 a valid blob that cannot drive this controller.

use wakesteer_runtime::{BlobError, ControllerError};

/// Result of every fallible C ABI function (`wakesteer_error` in C, an `int32_t`):
/// `WAKESTEER_ERROR_OK` (0) or the reason for the failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum WakesteerError {
    /// Success.
    Ok = 0,
    /// A pointer argument that must not be null was null.
    NullPointer = 1,
    /// A pointer is not aligned as its type needs: controller storage not aligned to
    /// `WAKESTEER_CONTROLLER_ALIGN`, or a sample, command or info struct misaligned.
    Misaligned = 2,
    /// The controller storage is shorter than `WAKESTEER_CONTROLLER_SIZE`.
    StorageTooSmall = 3,
    /// The storage holds no controller (never initialised, released, or overwritten).
    NotInitialized = 4,
    /// An argument is out of range: a blob length above `PTRDIFF_MAX` (or wrapping the
    /// address space), or controller storage that overlaps the blob.
    InvalidArgument = 5,
    /// The blob is shorter than its header says (or than 16 bytes): a cut-off file.
    BlobTruncated = 10,
    /// The buffer is longer than the blob's own length field.
    BlobTrailingBytes = 11,
    /// Not a wakesteer blob (the first 4 bytes are not `WSPB`).
    BlobBadMagic = 12,
    /// A format version this library does not read (it reads 1 and 2).
    BlobUnsupportedVersion = 13,
    /// Reserved flag bits are set.
    BlobUnsupportedFlags = 14,
    /// The CRC-32 trailer does not match: the blob is corrupt.
    BlobChecksumMismatch = 15,
    /// The body could not be decoded (malformed varint or field).
    BlobDecode = 16,
    /// Bytes left over after the last actor.
    BlobBodyTrailingBytes = 17,
    /// A header field is out of range (yaw range, rate, dead band, scaling, ...).
    BlobBadHeader = 18,
    /// Unknown action-mode code.
    BlobUnknownActionMode = 19,
    /// Unknown activation code in a layer.
    BlobUnknownActivation = 20,
    /// Layers that do not chain, wrong parameter count, or non-zero padding.
    BlobInconsistentShape = 21,
    /// Larger than this library was compiled for (actors, layers, width, window).
    BlobCapacityExceeded = 22,
    /// A weight or bias is NaN or infinite.
    BlobNonFiniteWeight = 23,
    /// The blob is not 4-byte aligned in memory.
    BlobMisaligned = 24,
    /// An actor names a turbine index outside the farm.
    BlobUnknownTurbine = 25,
    /// Two actors name the same turbine.
    BlobDuplicateTurbine = 26,
    /// Unknown blob kind code (format v2).
    BlobUnknownKind = 27,
    /// Unknown provenance source code.
    BlobUnknownSource = 28,
    /// Refused for a reason newer than this list (a runtime error this ABI version does not
    /// name).
    BlobInvalid = 29,
    /// A valid blob that is not a yaw policy of the 6-feature observation (a DEL surrogate,
    /// say): no controller runs it.
    NotAPolicy = 40,
    /// The blob has no actor for the requested turbine.
    NoActor = 41,
}

/// Every code, for the name table and the tests.
pub(crate) const ALL_CODES: [WakesteerError; 28] = [
    WakesteerError::Ok,
    WakesteerError::NullPointer,
    WakesteerError::Misaligned,
    WakesteerError::StorageTooSmall,
    WakesteerError::NotInitialized,
    WakesteerError::InvalidArgument,
    WakesteerError::BlobTruncated,
    WakesteerError::BlobTrailingBytes,
    WakesteerError::BlobBadMagic,
    WakesteerError::BlobUnsupportedVersion,
    WakesteerError::BlobUnsupportedFlags,
    WakesteerError::BlobChecksumMismatch,
    WakesteerError::BlobDecode,
    WakesteerError::BlobBodyTrailingBytes,
    WakesteerError::BlobBadHeader,
    WakesteerError::BlobUnknownActionMode,
    WakesteerError::BlobUnknownActivation,
    WakesteerError::BlobInconsistentShape,
    WakesteerError::BlobCapacityExceeded,
    WakesteerError::BlobNonFiniteWeight,
    WakesteerError::BlobMisaligned,
    WakesteerError::BlobUnknownTurbine,
    WakesteerError::BlobDuplicateTurbine,
    WakesteerError::BlobUnknownKind,
    WakesteerError::BlobUnknownSource,
    WakesteerError::BlobInvalid,
    WakesteerError::NotAPolicy,
    WakesteerError::NoActor,
];

impl WakesteerError {
    /// The code a refused blob gets.
    pub fn of_blob(e: &BlobError) -> Self {
        match e {
            BlobError::Truncated { .. } => WakesteerError::BlobTruncated,
            BlobError::TrailingBytes { .. } => WakesteerError::BlobTrailingBytes,
            BlobError::BadMagic(_) => WakesteerError::BlobBadMagic,
            BlobError::UnsupportedVersion(_) => WakesteerError::BlobUnsupportedVersion,
            BlobError::UnsupportedFlags(_) => WakesteerError::BlobUnsupportedFlags,
            BlobError::ChecksumMismatch { .. } => WakesteerError::BlobChecksumMismatch,
            BlobError::Decode(_) => WakesteerError::BlobDecode,
            BlobError::BodyTrailingBytes(_) => WakesteerError::BlobBodyTrailingBytes,
            BlobError::BadHeader(_) => WakesteerError::BlobBadHeader,
            BlobError::UnknownActionMode(_) => WakesteerError::BlobUnknownActionMode,
            BlobError::UnknownActivation { .. } => WakesteerError::BlobUnknownActivation,
            BlobError::InconsistentShape { .. } => WakesteerError::BlobInconsistentShape,
            BlobError::CapacityExceeded { .. } => WakesteerError::BlobCapacityExceeded,
            BlobError::NonFiniteWeight { .. } => WakesteerError::BlobNonFiniteWeight,
            BlobError::Misaligned { .. } => WakesteerError::BlobMisaligned,
            BlobError::UnknownTurbine { .. } => WakesteerError::BlobUnknownTurbine,
            BlobError::DuplicateTurbine(_) => WakesteerError::BlobDuplicateTurbine,
            BlobError::UnknownKind(_) => WakesteerError::BlobUnknownKind,
            BlobError::UnknownSource(_) => WakesteerError::BlobUnknownSource,
            _ => WakesteerError::BlobInvalid,
        }
    }

    /// The code a refused controller gets.
    pub fn of_controller(e: &ControllerError) -> Self {
        match e {
            ControllerError::UnknownTurbine(_) => WakesteerError::NoActor,
            ControllerError::NotAPolicy { .. } => WakesteerError::NotAPolicy,
            _ => WakesteerError::NotAPolicy,
        }
    }

    /// The code for a raw value, if it is one.
    pub fn from_code(code: i32) -> Option<Self> {
        ALL_CODES.iter().copied().find(|c| *c as i32 == code)
    }

    /// The C constant's name, NUL-terminated.
    pub fn name(self) -> &'static core::ffi::CStr {
        match self {
            WakesteerError::Ok => c"WAKESTEER_ERROR_OK",
            WakesteerError::NullPointer => c"WAKESTEER_ERROR_NULL_POINTER",
            WakesteerError::Misaligned => c"WAKESTEER_ERROR_MISALIGNED",
            WakesteerError::StorageTooSmall => c"WAKESTEER_ERROR_STORAGE_TOO_SMALL",
            WakesteerError::NotInitialized => c"WAKESTEER_ERROR_NOT_INITIALIZED",
            WakesteerError::InvalidArgument => c"WAKESTEER_ERROR_INVALID_ARGUMENT",
            WakesteerError::BlobTruncated => c"WAKESTEER_ERROR_BLOB_TRUNCATED",
            WakesteerError::BlobTrailingBytes => c"WAKESTEER_ERROR_BLOB_TRAILING_BYTES",
            WakesteerError::BlobBadMagic => c"WAKESTEER_ERROR_BLOB_BAD_MAGIC",
            WakesteerError::BlobUnsupportedVersion => c"WAKESTEER_ERROR_BLOB_UNSUPPORTED_VERSION",
            WakesteerError::BlobUnsupportedFlags => c"WAKESTEER_ERROR_BLOB_UNSUPPORTED_FLAGS",
            WakesteerError::BlobChecksumMismatch => c"WAKESTEER_ERROR_BLOB_CHECKSUM_MISMATCH",
            WakesteerError::BlobDecode => c"WAKESTEER_ERROR_BLOB_DECODE",
            WakesteerError::BlobBodyTrailingBytes => c"WAKESTEER_ERROR_BLOB_BODY_TRAILING_BYTES",
            WakesteerError::BlobBadHeader => c"WAKESTEER_ERROR_BLOB_BAD_HEADER",
            WakesteerError::BlobUnknownActionMode => c"WAKESTEER_ERROR_BLOB_UNKNOWN_ACTION_MODE",
            WakesteerError::BlobUnknownActivation => c"WAKESTEER_ERROR_BLOB_UNKNOWN_ACTIVATION",
            WakesteerError::BlobInconsistentShape => c"WAKESTEER_ERROR_BLOB_INCONSISTENT_SHAPE",
            WakesteerError::BlobCapacityExceeded => c"WAKESTEER_ERROR_BLOB_CAPACITY_EXCEEDED",
            WakesteerError::BlobNonFiniteWeight => c"WAKESTEER_ERROR_BLOB_NON_FINITE_WEIGHT",
            WakesteerError::BlobMisaligned => c"WAKESTEER_ERROR_BLOB_MISALIGNED",
            WakesteerError::BlobUnknownTurbine => c"WAKESTEER_ERROR_BLOB_UNKNOWN_TURBINE",
            WakesteerError::BlobDuplicateTurbine => c"WAKESTEER_ERROR_BLOB_DUPLICATE_TURBINE",
            WakesteerError::BlobUnknownKind => c"WAKESTEER_ERROR_BLOB_UNKNOWN_KIND",
            WakesteerError::BlobUnknownSource => c"WAKESTEER_ERROR_BLOB_UNKNOWN_SOURCE",
            WakesteerError::BlobInvalid => c"WAKESTEER_ERROR_BLOB_INVALID",
            WakesteerError::NotAPolicy => c"WAKESTEER_ERROR_NOT_A_POLICY",
            WakesteerError::NoActor => c"WAKESTEER_ERROR_NO_ACTOR",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_distinct_and_round_trip() {
        for (i, a) in ALL_CODES.iter().enumerate() {
            assert_eq!(WakesteerError::from_code(*a as i32), Some(*a));
            for b in &ALL_CODES[i + 1..] {
                assert_ne!(*a as i32, *b as i32);
                assert_ne!(a.name(), b.name());
            }
        }
        assert_eq!(WakesteerError::from_code(-1), None);
        assert_eq!(WakesteerError::from_code(30), None);
    }
}
