//! What a blob is ([`BlobKind`]) and where its weights came from ([`Source`]): the two
//! one-byte codes of the blob header, as typed enums.
//!
//! The codes are the wire values (`docs/blob-format.md`). Both enums are
//! `#[non_exhaustive]` so that a new kind or source is not a breaking change for code that
//! matches on them; a code this runtime does not know is refused by the parser
//! ([`crate::BlobError::UnknownKind`], [`crate::BlobError::UnknownSource`]), because a
//! reader that guessed could run a network for a purpose it was not made for.

/// What the networks of a blob compute. Format v2 stores it (body byte 0, blob offset 12);
/// for a v1 blob the parser infers it from the shapes ([`BlobKind::infer_v1`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
#[repr(u8)]
pub enum BlobKind {
    /// Yaw policy: one actor per controlled turbine, 6 observation inputs, one action
    /// output in [-1, 1]. The only kind [`crate::Controller`] runs.
    YawPolicy = 1,
    /// DEL surrogate (`trainer surrogate fit`, read by `wakesteer-sim`): an ensemble of
    /// networks from rotor-sector features to a 10-minute blade-root DEL, kNm. Its header's
    /// controller fields are placeholders.
    DelSurrogate = 2,
}

impl BlobKind {
    /// Decode the wire value (`None` for an unknown code; 0 is never a kind, so a zeroed
    /// header byte is refused).
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            1 => Some(BlobKind::YawPolicy),
            2 => Some(BlobKind::DelSurrogate),
            _ => None,
        }
    }

    /// The wire value.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The kind of a format-v1 blob, which does not store one: 6 inputs is a yaw policy
    /// (every v1 writer gave policies exactly the 6-feature observation), anything else a
    /// DEL surrogate (9, 11 or 13 inputs as shipped). Every v1 network ends in one output,
    /// which the parser checks for both kinds.
    pub fn infer_v1(input_dim: u8) -> Self {
        if input_dim == crate::blob::POLICY_INPUT_DIM {
            BlobKind::YawPolicy
        } else {
            BlobKind::DelSurrogate
        }
    }
}

/// Who made the weights (provenance; it does not change how a blob is read or run).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
#[repr(u8)]
pub enum Source {
    /// Seeded random weights (`export::synthetic`, `trainer export --synthetic`).
    Synthetic = 0,
    /// A policy trained by `trainer train`.
    Trained = 1,
    /// A DEL surrogate fitted by `trainer surrogate fit`.
    SurrogateFit = 2,
    /// Weights trained outside wakesteer and exported by the Python package
    /// (`wakesteer.export`).
    External = 3,
}

impl Source {
    /// Decode the wire value (`None` for an unknown code).
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Source::Synthetic),
            1 => Some(Source::Trained),
            2 => Some(Source::SurrogateFit),
            3 => Some(Source::External),
            _ => None,
        }
    }

    /// The wire value.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Lower-case name for summaries.
    pub fn name(self) -> &'static str {
        match self {
            Source::Synthetic => "synthetic",
            Source::Trained => "trained",
            Source::SurrogateFit => "surrogate fit",
            Source::External => "external",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_unknown_codes_are_none() {
        for code in 0..=255u8 {
            if let Some(k) = BlobKind::from_code(code) {
                assert_eq!(k.code(), code);
            } else {
                assert!(!(1..=2).contains(&code), "kind {code} lost");
            }
            if let Some(s) = Source::from_code(code) {
                assert_eq!(s.code(), code);
            } else {
                assert!(code > 3, "source {code} lost");
            }
        }
        assert_eq!(BlobKind::from_code(0), None);
        assert_eq!(BlobKind::infer_v1(6), BlobKind::YawPolicy);
        for d in [1, 9, 11, 13] {
            assert_eq!(BlobKind::infer_v1(d), BlobKind::DelSurrogate);
        }
    }
}
