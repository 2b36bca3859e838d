//! The C ABI (`runtime-ffi`) driven from C on the host: `runtime-ffi/tests/c/host_test.c`,
//! compiled by the system `cc` against `wakesteer.h` and `libwakesteer.a`, replays the fault
//! trace and gives the Rust `Controller`'s commands bit for bit (v2 and v1 blobs, setpoint
//! and yaw-change mode, with and without a dead band, shipped trained policies); refuses
//! every non-policy with a named error; refuses every corrupted blob of the corruption suite
//! with the code of the Rust parser's error, keeping every accepted blob's commands inside
//! its limits; and survives null, misaligned and short pointers and sizes.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use wakesteer_export::{
    build_blob, encode_unchecked, encode_v1_unchecked, synthetic, trace, ActionMode, AlignedBytes,
    BlobKind, PolicySpec,
};
use wakesteer_runtime::blob::{CRC32, PREAMBLE_LEN};
use wakesteer_runtime::{BlobError, Controller, ControllerError, Policy};
use wakesteer_tests::{build_c_host_test, host_commands, parse_firmware_output, small_policy_spec};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn work_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("c-abi")
}

/// The host C program, built once per test process.
fn host_test() -> &'static Path {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| build_c_host_test(&work_dir()).unwrap_or_else(|e| panic!("{e}")))
}

/// Run the C program; (exit code, stdout).
fn run_c(args: &[&Path]) -> (i32, String) {
    let out = Command::new(host_test())
        .args(args)
        .output()
        .expect("host_test runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = work_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The C ABI code of a Rust parser error: the mapping `docs/c-api.md` documents.
fn blob_code(e: &BlobError) -> i32 {
    match e {
        BlobError::Truncated { .. } => 10,
        BlobError::TrailingBytes { .. } => 11,
        BlobError::BadMagic(_) => 12,
        BlobError::UnsupportedVersion(_) => 13,
        BlobError::UnsupportedFlags(_) => 14,
        BlobError::ChecksumMismatch { .. } => 15,
        BlobError::Decode(_) => 16,
        BlobError::BodyTrailingBytes(_) => 17,
        BlobError::BadHeader(_) => 18,
        BlobError::UnknownActionMode(_) => 19,
        BlobError::UnknownActivation { .. } => 20,
        BlobError::InconsistentShape { .. } => 21,
        BlobError::CapacityExceeded { .. } => 22,
        BlobError::NonFiniteWeight { .. } => 23,
        BlobError::Misaligned { .. } => 24,
        BlobError::UnknownTurbine { .. } => 25,
        BlobError::DuplicateTurbine(_) => 26,
        BlobError::UnknownKind(_) => 27,
        BlobError::UnknownSource(_) => 28,
        other => panic!("no C code for {other:?}"),
    }
}

const NOT_A_POLICY: i32 = 40;
const NO_ACTOR: i32 = 41;

/// What the C ABI must answer for `blob`: the validation code and kind, and per turbine
/// 0..min(n_turbines, 4) (or turbine 0 alone for a refused blob) the init code.
fn expected(blob: &[u8]) -> (i32, i32, Vec<i32>) {
    let a = AlignedBytes::new(blob);
    let parsed = Policy::from_bytes(a.as_bytes());
    match parsed {
        Err(e) => (blob_code(&e), 0, vec![blob_code(&e)]),
        Ok(p) => {
            let n = p.header().n_turbines.min(4);
            let init = (0..n)
                .map(|t| match Controller::new(&p, t) {
                    Ok(_) => 0,
                    Err(ControllerError::NotAPolicy { .. }) => NOT_A_POLICY,
                    Err(ControllerError::UnknownTurbine(_)) => NO_ACTOR,
                    Err(e) => panic!("no C code for {e:?}"),
                })
                .collect();
            (0, p.kind().code() as i32, init)
        }
    }
}

/// Bundle file for `host_test blobs`: "WSBN", u32 count, per blob u32 length and the bytes
/// padded to 4.
fn bundle(blobs: &[Vec<u8>]) -> Vec<u8> {
    let mut out = b"WSBN".to_vec();
    out.extend_from_slice(&(blobs.len() as u32).to_le_bytes());
    for b in blobs {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b);
        out.resize(out.len().next_multiple_of(4), 0);
    }
    out
}

/// Runs every blob through the C ABI (`host_test blobs`) and checks each answer against the
/// Rust runtime's, and that no controller it made left its limits on the trace. Returns the
/// number of blobs the C ABI validated.
fn check_blobs_through_c(tag: &str, blobs: &[Vec<u8>]) -> usize {
    let b = write(&format!("{tag}.bundle"), &bundle(blobs));
    let tr = write(
        &format!("{tag}-trace.bin"),
        &trace::synthetic_trace(7, 120, 2).to_bytes(),
    );
    let (code, out) = run_c(&[Path::new("blobs"), &b, &tr]);
    assert_eq!(
        code,
        0,
        "host_test blobs: {}",
        &out[out.len().saturating_sub(400)..]
    );
    let mut lines = out.lines();
    let mut accepted = 0;
    for (i, blob) in blobs.iter().enumerate() {
        let (v, kind, init) = expected(blob);
        let line = lines
            .next()
            .unwrap_or_else(|| panic!("{tag}: no line for blob {i}"));
        assert_eq!(
            line,
            format!("V {i} {v} {kind}"),
            "{tag}: blob {i} validation"
        );
        accepted += (v == 0) as usize;
        for (t, want) in init.iter().enumerate() {
            let line = lines
                .next()
                .unwrap_or_else(|| panic!("{tag}: no init line {i}/{t}"));
            // `I <blob> <turbine> <init code> <commands outside limits>`
            assert_eq!(
                line,
                format!("I {i} {t} {want} 0"),
                "{tag}: blob {i} turbine {t} (init code, limit violations)"
            );
        }
    }
    assert_eq!(lines.next(), None, "{tag}: extra output");
    accepted
}

/// The blobs whose commands the C program must reproduce, by name.
fn policies() -> Vec<(String, Vec<u8>)> {
    let mut with_band = synthetic::paper_synthetic_policy(1);
    with_band.header.yaw_deadband_deg = 0.5;
    let mut yaw_change = synthetic::synthetic_policy(18, 3, &[16, 8]);
    yaw_change.header.action_mode = ActionMode::YawChange as u8;
    yaw_change.header.yaw_min_deg = -12.0;
    yaw_change.header.yaw_max_deg = 25.0;
    yaw_change.header.window_len = 8;
    yaw_change.header.yaw_deadband_deg = 1.0;
    let read = |p: &str| std::fs::read(repo().join(p)).unwrap();
    vec![
        (
            "paper synthetic v2".into(),
            build_blob(&synthetic::paper_synthetic_policy(1)).unwrap(),
        ),
        (
            "paper synthetic v2, 0.5 deg dead band".into(),
            build_blob(&with_band).unwrap(),
        ),
        (
            "small yaw-change v2, 1 deg dead band".into(),
            build_blob(&yaw_change).unwrap(),
        ),
        (
            "v1 fixture small-yaw-change".into(),
            read("tests/fixtures/v1/small-yaw-change.bin"),
        ),
        (
            "shipped trained v1 dmax-20".into(),
            read("tests/fixtures/v1/paper-dmax-20.bin"),
        ),
    ]
}

#[test]
fn c_host_program_matches_the_rust_controller_bit_for_bit() {
    let tr = trace::synthetic_trace(7, 2400, 3);
    let trace_path = write("trace.bin", &tr.to_bytes());
    for (i, (name, blob)) in policies().iter().enumerate() {
        let p = write(&format!("policy-{i}.bin"), blob);
        let (code, out) = run_c(&[Path::new("trace"), &p, &trace_path]);
        assert_eq!(code, 0, "{name}: {}", &out[out.len().saturating_sub(300)..]);
        assert!(out.starts_with("BEGIN 2400 3\n") && out.ends_with("END\n"));
        let c = parse_firmware_output(&out).unwrap();
        let rust = host_commands(blob, &tr);
        assert_eq!(c.len(), 2400 * 3, "{name}");
        assert_eq!(rust.len(), c.len());
        let differ: Vec<_> = rust.iter().zip(&c).filter(|(r, c)| r != c).collect();
        assert!(
            differ.is_empty(),
            "{name}: {} of {} commands differ (rust, c): {:?}",
            differ.len(),
            c.len(),
            differ[0]
        );
        for s in 0..3 {
            assert!(c.iter().any(|x| x.status == s), "{name}: no status {s}");
        }
        eprintln!("{name}: {} commands bit-identical from C and Rust", c.len());
    }
}

fn with_inputs(mut spec: PolicySpec, dim: usize) -> PolicySpec {
    spec.header.input_dim = dim as u8;
    for a in &mut spec.actors {
        a.layers[0] = synthetic::random_layer(
            &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1),
            dim,
            8,
            wakesteer_export::Activation::Relu,
        );
    }
    spec
}

#[test]
fn c_abi_refuses_every_non_policy_with_a_named_error() {
    let surrogate = std::fs::read(repo().join("sim/data/del_surrogate.bin")).unwrap();
    // The shipped DEL surrogate through the trace replay: refused by name.
    let p = write("surrogate.bin", &surrogate);
    let tr = write(
        "trace-refuse.bin",
        &trace::synthetic_trace(7, 10, 3).to_bytes(),
    );
    let (code, out) = run_c(&[Path::new("trace"), &p, &tr]);
    assert_eq!(code, 5, "{out}");
    assert!(
        out.contains("ERROR init turbine 0: WAKESTEER_ERROR_NOT_A_POLICY"),
        "{out}"
    );

    let mut six_input_surrogate = small_policy_spec(4);
    six_input_surrogate.header.kind = BlobKind::DelSurrogate;
    let mut nine_input_surrogate = with_inputs(small_policy_spec(5), 9);
    nine_input_surrogate.header.kind = BlobKind::DelSurrogate;
    let wrong_width_policy = with_inputs(small_policy_spec(5), 9); // kind: yaw policy
    let cases: Vec<(&str, Vec<u8>, i32)> = vec![
        (
            "shipped DEL surrogate (v1, kind inferred)",
            surrogate,
            NOT_A_POLICY,
        ),
        (
            "v2 DEL surrogate with 6 inputs",
            build_blob(&six_input_surrogate).unwrap(),
            NOT_A_POLICY,
        ),
        (
            "v2 DEL surrogate with 9 inputs",
            build_blob(&nine_input_surrogate).unwrap(),
            NOT_A_POLICY,
        ),
        (
            "v1 blob with 9 inputs (inferred surrogate)",
            encode_v1_unchecked(&nine_input_surrogate).unwrap(),
            NOT_A_POLICY,
        ),
        (
            "v2 yaw policy of the wrong width (9 inputs)",
            encode_unchecked(&wrong_width_policy).unwrap(),
            18, // WAKESTEER_ERROR_BLOB_BAD_HEADER: the parser refuses it already
        ),
    ];
    let blobs: Vec<Vec<u8>> = cases.iter().map(|c| c.1.clone()).collect();
    check_blobs_through_c("non-policies", &blobs);
    for (name, blob, want) in &cases {
        let (_, _, init) = expected(blob);
        assert!(init.iter().all(|c| c == want), "{name}: {init:?}");
    }
    // Every blob the repository ships, through the C ABI as through Rust.
    let mut shipped = Vec::new();
    for dir in ["reports", "sim/data", "tests/fixtures"] {
        for e in walk(&repo().join(dir)) {
            shipped.push(std::fs::read(e).unwrap());
        }
    }
    assert!(shipped.len() >= 8, "{} shipped blobs", shipped.len());
    let valid = check_blobs_through_c("shipped", &shipped);
    assert_eq!(valid, shipped.len(), "every shipped blob validates");
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() && e.file_name() != "runs" {
            out.extend(walk(&p));
        } else if p.extension().is_some_and(|x| x == "bin") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// Recompute the CRC trailer after an edit, when the length field still fits the buffer.
fn fix_crc(b: &mut [u8]) {
    let total = u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize;
    if total == b.len() && total >= 16 {
        let crc = CRC32.checksum(&b[..total - 4]);
        b[total - 4..].copy_from_slice(&crc.to_le_bytes());
    }
}

#[test]
fn c_abi_refuses_every_corrupted_blob_and_keeps_commands_in_limits() {
    let mut band = small_policy_spec(3);
    band.header.yaw_deadband_deg = 1.25;
    let originals = [
        build_blob(&small_policy_spec(3)).unwrap(),
        build_blob(&band).unwrap(),
        encode_v1_unchecked(&small_policy_spec(3)).unwrap(),
    ];
    let mut blobs = Vec::new();
    let mut refused_expected = 0;
    for blob in &originals {
        // Every truncation and every single-bit flip.
        for len in 0..blob.len() {
            blobs.push(blob[..len].to_vec());
        }
        for bit in 0..blob.len() * 8 {
            let mut c = blob.clone();
            c[bit / 8] ^= 1 << (bit % 8);
            blobs.push(c);
        }
        refused_expected += blob.len() * 9;
        // One byte appended.
        let mut c = blob.clone();
        c.push(0);
        blobs.push(c);
        refused_expected += 1;
    }
    // Past the CRC: preamble and header bytes rewritten, CRC recomputed (refused, or
    // accepted and then run through the trace inside its limits).
    for at in 0..PREAMBLE_LEN + 60 {
        let orig = originals[1][at];
        for v in [
            0x00,
            0x01,
            0x02,
            0x03,
            0x7f,
            0x80,
            0xff,
            orig ^ 0x01,
            orig ^ 0x40,
        ] {
            if v != orig {
                let mut b = originals[1].clone();
                b[at] = v;
                fix_crc(&mut b);
                blobs.push(b);
            }
        }
    }
    // Malformed contents behind a valid CRC, each with its own error.
    let spec_with = |f: &dyn Fn(&mut PolicySpec)| {
        let mut s = small_policy_spec(5);
        f(&mut s);
        encode_unchecked(&s).unwrap()
    };
    blobs.push(spec_with(&|s| s.actors[1].layers[0].weights[3] = f32::NAN));
    blobs.push(spec_with(&|s| s.actors[1].turbine = 7));
    blobs.push(spec_with(&|s| s.actors[1].turbine = 0));
    blobs.push(spec_with(&|s| s.header.action_mode = 9));
    blobs.push(spec_with(&|s| s.header.window_len = 1000));
    blobs.push(spec_with(&|s| {
        s.actors[0].layers.remove(1);
    }));
    blobs.push(encode_unchecked(&synthetic::synthetic_policy(1, 1, &[300])).unwrap());
    let n = blobs.len();
    let accepted = check_blobs_through_c("corrupted", &blobs);
    let refused = n - accepted;
    assert!(refused >= refused_expected, "{refused} refused");
    eprintln!(
        "C ABI: {n} corrupted blobs, {refused} refused with the Rust error's code, {accepted} \
         header rewrites accepted with every command inside its limits"
    );
}

#[test]
fn c_abi_survives_hostile_pointers_and_sizes() {
    let p = write("hostile.bin", &build_blob(&small_policy_spec(3)).unwrap());
    let (code, out) = run_c(&[Path::new("hostile"), &p]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("PASSED 0 failure(s)"), "{out}");
    assert!(!out.contains("FAIL"), "{out}");
    let checks = out.lines().filter(|l| l.starts_with("OK ")).count();
    assert!(checks >= 60, "only {checks} checks ran:\n{out}");
    eprintln!("C ABI: {checks} hostile-input checks passed");
}
