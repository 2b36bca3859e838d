//! Blob writer: preamble, postcard body with aligned parameters, CRC trailer. Writes format
//! v2; [`encode_v1_unchecked`] writes v1 for compatibility tests (old readers, v1 fixtures).

use crate::{AlignedBytes, PolicySpec};
use std::fmt;
use wakesteer_runtime::blob::{
    ActorRecord, HeaderV1, HeaderV2, LayerRecord, CRC32, FORMAT_V1, FORMAT_VERSION, MAGIC,
    PREAMBLE_LEN, TRAILER_LEN,
};
use wakesteer_runtime::{BlobError, LayerView, Policy};

/// Why a blob could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum ExportError {
    /// The arrays do not match the declared shapes.
    Shape(String),
    /// The runtime's parser rejected the result.
    Invalid(BlobError),
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportError::Shape(s) => write!(f, "shape error: {s}"),
            ExportError::Invalid(e) => write!(f, "the runtime rejects this policy: {e}"),
        }
    }
}

impl std::error::Error for ExportError {}

/// Length in bytes of postcard's varint encoding of `n`.
fn varint_len(mut n: usize) -> usize {
    let mut k = 1;
    while n >= 0x80 {
        n >>= 7;
        k += 1;
    }
    k
}

/// Build the blob and validate it with `Policy::from_bytes`.
pub fn build_blob(spec: &PolicySpec) -> Result<Vec<u8>, ExportError> {
    let out = encode_unchecked(spec)?;
    let aligned = AlignedBytes::new(&out);
    Policy::from_bytes(aligned.as_bytes()).map_err(ExportError::Invalid)?;
    Ok(out)
}

/// Encode without asking the runtime whether it accepts the result (for tests that need
/// well-formed but invalid blobs: NaN weights, too-wide layers, unknown turbines).
pub fn encode_unchecked(spec: &PolicySpec) -> Result<Vec<u8>, ExportError> {
    let header = postcard::to_allocvec(&HeaderV2::of(&spec.header))
        .map_err(|e| ExportError::Shape(format!("postcard: {e}")))?;
    encode(spec, FORMAT_VERSION, &header)
}

/// Format v1, as written before v2 (no kind byte, no dead band), unvalidated: for tests
/// that need old blobs. v1 cannot say a dead band or a kind other than the one v1 readers
/// infer from `input_dim`, so such a spec is an error rather than a blob that would run
/// differently.
pub fn encode_v1_unchecked(spec: &PolicySpec) -> Result<Vec<u8>, ExportError> {
    let v1 = HeaderV1::of(&spec.header).ok_or_else(|| {
        ExportError::Shape(format!(
            "format v1 cannot hold kind {:?} with input_dim {} or dead band {} deg",
            spec.header.kind, spec.header.input_dim, spec.header.yaw_deadband_deg
        ))
    })?;
    let header =
        postcard::to_allocvec(&v1).map_err(|e| ExportError::Shape(format!("postcard: {e}")))?;
    encode(spec, FORMAT_V1, &header)
}

/// Preamble for `version`, the encoded `header`, the actors, the trailer.
fn encode(spec: &PolicySpec, version: u16, header: &[u8]) -> Result<Vec<u8>, ExportError> {
    let mut out = Vec::with_capacity(1024);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes()); // total length, patched below
    debug_assert_eq!(out.len(), PREAMBLE_LEN);
    // Each piece is a postcard value; their concatenation is the postcard encoding of the body.
    let ser = |out: &mut Vec<u8>, bytes: Vec<u8>| out.extend_from_slice(&bytes);
    let enc = |e: postcard::Error| ExportError::Shape(format!("postcard: {e}"));
    out.extend_from_slice(header);
    ser(
        &mut out,
        postcard::to_allocvec(&(spec.actors.len() as u32)).map_err(enc)?,
    );
    for (ai, actor) in spec.actors.iter().enumerate() {
        let rec = ActorRecord {
            turbine: actor.turbine,
            n_layers: actor.layers.len() as u32,
        };
        ser(&mut out, postcard::to_allocvec(&rec).map_err(enc)?);
        for (li, l) in actor.layers.iter().enumerate() {
            if l.weights.len() != l.inputs * l.outputs || l.bias.len() != l.outputs {
                return Err(ExportError::Shape(format!(
                    "actor {ai} layer {li}: {} weights and {} biases for {}x{}",
                    l.weights.len(),
                    l.bias.len(),
                    l.outputs,
                    l.inputs
                )));
            }
            if l.inputs > u16::MAX as usize || l.outputs > u16::MAX as usize {
                return Err(ExportError::Shape(format!(
                    "actor {ai} layer {li}: width over 65535"
                )));
            }
            let mut params = Vec::with_capacity(4 * (l.weights.len() + l.bias.len()));
            // Weights in the runtime's order (4-row blocks interleaved by input), then biases.
            let mut stored = vec![0.0f32; l.weights.len()];
            for o in 0..l.outputs {
                for i in 0..l.inputs {
                    stored[LayerView::weight_index(l.inputs, l.outputs, o, i)] =
                        l.weights[o * l.inputs + i];
                }
            }
            for v in stored.iter().chain(&l.bias) {
                params.extend_from_slice(&v.to_le_bytes());
            }
            // Offset after inputs, outputs, activation; then pad (len byte + p bytes), then
            // the params' varint length: choose p so the params start 4-byte aligned.
            let head =
                postcard::to_allocvec(&(l.inputs as u16, l.outputs as u16, l.activation as u8))
                    .map_err(enc)?;
            let start = out.len() + head.len() + 1 + varint_len(params.len());
            let pad_len = (4 - start % 4) % 4;
            let pad = [0u8; 3];
            let rec = LayerRecord {
                inputs: l.inputs as u16,
                outputs: l.outputs as u16,
                activation: l.activation as u8,
                pad: &pad[..pad_len],
                params: &params,
            };
            ser(&mut out, postcard::to_allocvec(&rec).map_err(enc)?);
        }
    }
    let total = out.len() + TRAILER_LEN;
    out[8..12].copy_from_slice(&(total as u32).to_le_bytes());
    let crc = CRC32.checksum(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::synthetic_policy;
    use wakesteer_runtime::{BlobKind, Source};

    fn f32_at(b: &[u8], at: usize) -> f32 {
        f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
    }

    /// The offsets `docs/blob-format.md` gives for v2 and v1 are where the writers put them.
    #[test]
    fn header_fields_sit_at_the_documented_offsets() {
        let mut spec = synthetic_policy(1, 2, &[4]);
        spec.header.yaw_deadband_deg = 0.75;
        spec.header.window_len = 17;
        spec.header.provenance.source = Source::External;
        let v2 = build_blob(&spec).unwrap();
        assert_eq!(u16::from_le_bytes([v2[4], v2[5]]), 2);
        assert_eq!(v2[12], BlobKind::YawPolicy as u8);
        assert_eq!((v2[13], v2[14]), (2, 6));
        assert_eq!(f32_at(&v2, 15), 10.0);
        assert_eq!(f32_at(&v2, 28), 0.25);
        assert_eq!(f32_at(&v2, 32), 0.75);
        assert_eq!(v2[36], 17);
        assert_eq!(f32_at(&v2, 93), 90.0);
        assert_eq!(v2[97], 3);

        spec.header.yaw_deadband_deg = 0.0;
        let v1 = encode_v1_unchecked(&spec).unwrap();
        assert_eq!(u16::from_le_bytes([v1[4], v1[5]]), 1);
        assert_eq!((v1[12], v1[13]), (2, 6));
        assert_eq!(f32_at(&v1, 27), 0.25);
        assert_eq!(v1[31], 17);
        assert_eq!(f32_at(&v1, 88), 90.0);
        assert_eq!(v1[92], 3);
        let a = AlignedBytes::new(&v1);
        let p = Policy::from_bytes(a.as_bytes()).unwrap();
        assert_eq!(p.format_version(), 1);
        assert_eq!(p.header(), &spec.header, "v1 round trip");
    }

    #[test]
    fn the_summary_says_version_kind_dead_band_and_source() {
        let mut spec = synthetic_policy(1, 1, &[4]);
        spec.header.yaw_deadband_deg = 1.5;
        let b = build_blob(&spec).unwrap();
        let a = AlignedBytes::new(&b);
        let s = crate::summary(&Policy::from_bytes(a.as_bytes()).unwrap(), b.len());
        for want in [
            "blob v2",
            "YawPolicy",
            "dead band      1.5 deg",
            "synthetic",
        ] {
            assert!(s.contains(want), "{want:?} missing from\n{s}");
        }
    }
}
