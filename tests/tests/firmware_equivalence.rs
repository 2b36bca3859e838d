//! The runtime on x86_64 and the firmware on a QEMU Cortex-M4F give the same bits for every
//! command of a 2,400-sample trace with faults; the link-time no-panic check passes and
//! catches a deliberate panic path; the firmware rejects a corrupt blob with its exit code.

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Duration;
use wakesteer_export::{build_blob, synthetic, trace};
use wakesteer_tests::{build_firmware, host_commands, parse_firmware_output, run_qemu};

/// Firmware builds share one output folder: run them one at a time.
static FIRMWARE: Mutex<()> = Mutex::new(());

fn inputs(tag: &str) -> (PathBuf, PathBuf, Vec<u8>, trace::ScadaTrace) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fw-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    let blob = build_blob(&synthetic::paper_synthetic_policy(1)).unwrap();
    let tr = trace::synthetic_trace(7, 2400, 3);
    let (p, t) = (dir.join("policy.bin"), dir.join("trace.bin"));
    std::fs::write(&p, &blob).unwrap();
    std::fs::write(&t, tr.to_bytes()).unwrap();
    (p, t, blob, tr)
}

#[test]
fn firmware_under_qemu_matches_host_bit_for_bit() {
    let (p, t, blob, tr) = inputs("equiv");
    let elf = {
        let _g = FIRMWARE.lock().unwrap_or_else(|e| e.into_inner());
        build_firmware("firmware", &[], &p, &t).expect("firmware builds")
    };
    let (code, out) = run_qemu(&elf, Duration::from_secs(120)).expect("qemu runs");
    assert_eq!(
        code,
        0,
        "firmware exit code; output tail: {}",
        &out[out.len().saturating_sub(500)..]
    );
    assert!(
        out.contains("BEGIN 2400 3") && out.contains("END"),
        "incomplete output"
    );
    let target = parse_firmware_output(&out).unwrap();
    let host = host_commands(&blob, &tr);
    assert_eq!(target.len(), 2400 * 3);
    assert_eq!(host.len(), target.len());
    let mismatches: Vec<_> = host
        .iter()
        .zip(&target)
        .filter(|(h, f)| !h.matches(f))
        .collect();
    assert!(
        mismatches.is_empty(),
        "{} of {} commands differ; first: {:?}",
        mismatches.len(),
        host.len(),
        mismatches[0]
    );
    // The trace exercised every status but NetworkFault.
    for s in 0..3 {
        assert!(
            host.iter().any(|c| c.status == s),
            "no command with status {s}"
        );
    }
    eprintln!(
        "{} commands bit-identical on x86_64 and QEMU Cortex-M4F",
        host.len()
    );
}

#[test]
fn nopanic_link_check_passes_and_catches_a_panic_path() {
    let (p, t, _, _) = inputs("nopanic");
    let _g = FIRMWARE.lock().unwrap_or_else(|e| e.into_inner());
    build_firmware("nopanic-check", &[], &p, &t).expect("no panic path in from_bytes/new/step");
    let err = build_firmware("nopanic-check", &["canary"], &p, &t)
        .expect_err("a deliberate panic path must fail to link");
    assert!(
        err.contains("wakesteer_runtime_panic_path_is_reachable"),
        "unexpected failure: {err}"
    );
}

#[test]
fn firmware_rejects_a_corrupt_blob_with_exit_code_2() {
    let (p, t, mut blob, _) = inputs("corrupt");
    blob[1000] ^= 0x10;
    std::fs::write(&p, &blob).unwrap();
    let elf = {
        let _g = FIRMWARE.lock().unwrap_or_else(|e| e.into_inner());
        build_firmware("firmware", &[], &p, &t).expect("firmware builds")
    };
    let (code, out) = run_qemu(&elf, Duration::from_secs(60)).unwrap();
    assert_eq!(code, 2, "output: {out}");
    assert!(out.contains("ERROR policy rejected"));
}
