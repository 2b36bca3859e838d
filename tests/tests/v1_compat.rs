//! Format v1 still reads, and runs exactly as before format v2 and the dead band: the v1
//! fixtures (written by the v1 code, `tests/fixtures/v1/README.md`) and a shipped v1 policy
//! give the v1 runtime's commands over the fault trace bit for bit, read as v1 and
//! re-encoded as v2 (dead band 0).

use std::path::{Path, PathBuf};
use wakesteer_export::{
    build_blob, encode_v1_unchecked, spec_of, trace, AlignedBytes, BlobKind, Source,
};
use wakesteer_runtime::{Policy, FORMAT_V1, FORMAT_V2};
use wakesteer_tests::{host_commands, read_command_bits, CommandBits, FIXTURE_TRACE_SAMPLES};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(repo().join("tests/fixtures/v1").join(name)).unwrap()
}

fn assert_same(name: &str, got: &[CommandBits], want: &[CommandBits]) {
    assert_eq!(got.len(), want.len(), "{name}: command count");
    let diff: Vec<_> = got.iter().zip(want).filter(|(g, w)| g != w).collect();
    assert!(
        diff.is_empty(),
        "{name}: {} of {} commands differ from the v1 runtime's; first (now, then): {:?}",
        diff.len(),
        want.len(),
        diff[0]
    );
}

#[test]
fn v1_blobs_give_the_v1_runtimes_commands_bit_for_bit() {
    let tr = trace::synthetic_trace(7, FIXTURE_TRACE_SAMPLES, 3);
    let cases = [
        ("small-setpoint", fixture("small-setpoint.bin")),
        ("small-yaw-change", fixture("small-yaw-change.bin")),
        ("paper-dmax-20", fixture("paper-dmax-20.bin")),
    ];
    for (name, blob) in cases {
        let want = read_command_bits(&fixture(&format!("{name}.commands"))).unwrap();
        let a = AlignedBytes::new(&blob);
        let p = Policy::from_bytes(a.as_bytes()).unwrap();
        assert_eq!(p.format_version(), FORMAT_V1, "{name}");
        assert_eq!(p.kind(), BlobKind::YawPolicy, "{name}: kind inferred");
        assert_eq!(p.header().yaw_deadband_deg.to_bits(), 0, "{name}");
        assert_same(name, &host_commands(&blob, &tr), &want);
        // Re-encoded as v2 (dead band 0): the same commands.
        let v2 = build_blob(&spec_of(&p)).unwrap();
        let b = AlignedBytes::new(&v2);
        let q = Policy::from_bytes(b.as_bytes()).unwrap();
        assert_eq!(q.format_version(), FORMAT_V2);
        assert_eq!(q.header(), p.header(), "{name}: v1 -> v2 header");
        assert_same(&format!("{name} as v2"), &host_commands(&v2, &tr), &want);
        // The fixture exercised warm-up, normal control and sensor faults.
        for s in 0..3 {
            assert!(want.iter().any(|c| c.status == s), "{name}: status {s}");
        }
    }
}

/// The v1 writer kept for tests is the old writer: it reproduces the fixtures byte for byte.
#[test]
fn the_v1_writer_reproduces_the_v1_fixtures_byte_for_byte() {
    for name in ["small-setpoint.bin", "small-yaw-change.bin"] {
        let old = fixture(name);
        let a = AlignedBytes::new(&old);
        let p = Policy::from_bytes(a.as_bytes()).unwrap();
        assert_eq!(p.header().provenance.source, Source::Synthetic);
        assert_eq!(encode_v1_unchecked(&spec_of(&p)).unwrap(), old, "{name}");
    }
    let shipped = fixture("paper-dmax-20.bin");
    let a = AlignedBytes::new(&shipped);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    assert_eq!(p.header().provenance.source, Source::Trained);
    assert_eq!(encode_v1_unchecked(&spec_of(&p)).unwrap(), shipped);
}

/// What v1 cannot say is refused by the v1 writer, not silently dropped.
#[test]
fn the_v1_writer_refuses_a_dead_band_or_a_kind_v1_would_misread() {
    let mut s = wakesteer_tests::small_policy_spec(1);
    assert!(encode_v1_unchecked(&s).is_ok());
    s.header.yaw_deadband_deg = 0.5;
    assert!(encode_v1_unchecked(&s).is_err());
    s.header.yaw_deadband_deg = 0.0;
    s.header.kind = BlobKind::DelSurrogate; // input_dim 6: v1 would read a yaw policy
    assert!(encode_v1_unchecked(&s).is_err());
}
