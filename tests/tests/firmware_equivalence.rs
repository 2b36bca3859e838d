//! The runtime on x86_64 and the firmware on a QEMU Cortex-M4F give the same bits for every
//! command of a 2,400-sample trace with faults, for a format-v2 blob without and with a yaw
//! dead band; the link-time no-panic check passes and catches a deliberate panic path; the
//! firmware rejects a corrupt blob and a DEL surrogate blob with their exit codes.

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Duration;
use wakesteer_export::{build_blob, synthetic, trace, PolicySpec};
use wakesteer_tests::{
    build_firmware, host_commands, parse_firmware_output, run_qemu, CommandBits,
};

/// Firmware builds share one output folder: run them one at a time.
static FIRMWARE: Mutex<()> = Mutex::new(());

fn inputs(tag: &str) -> (PathBuf, PathBuf, Vec<u8>, trace::ScadaTrace) {
    inputs_for(tag, &synthetic::paper_synthetic_policy(1))
}

fn inputs_for(tag: &str, spec: &PolicySpec) -> (PathBuf, PathBuf, Vec<u8>, trace::ScadaTrace) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fw-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    let blob = build_blob(spec).unwrap();
    let tr = trace::synthetic_trace(7, 2400, 3);
    let (p, t) = (dir.join("policy.bin"), dir.join("trace.bin"));
    std::fs::write(&p, &blob).unwrap();
    std::fs::write(&t, tr.to_bytes()).unwrap();
    (p, t, blob, tr)
}

/// Builds the firmware with `spec`, runs the trace under QEMU, compares every command with
/// the host's; returns the host's commands.
fn firmware_matches_host(tag: &str, spec: &PolicySpec) -> Vec<CommandBits> {
    let (p, t, blob, tr) = inputs_for(tag, spec);
    // Held through the run too: another test's build would overwrite this ELF.
    let _g = FIRMWARE.lock().unwrap_or_else(|e| e.into_inner());
    let elf = build_firmware("firmware", &[], &p, &t).expect("firmware builds");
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
        "{tag}: {} commands bit-identical on x86_64 and QEMU Cortex-M4F",
        host.len()
    );
    host
}

#[test]
fn firmware_under_qemu_matches_host_bit_for_bit() {
    firmware_matches_host("equiv", &synthetic::paper_synthetic_policy(1));
}

/// A v2 blob with a 0.5 deg dead band: the firmware holds and yaws exactly when the host
/// does. The band must change commands on this trace, or the comparison would show nothing.
#[test]
fn firmware_under_qemu_matches_host_with_a_dead_band() {
    let mut spec = synthetic::paper_synthetic_policy(1);
    spec.header.yaw_deadband_deg = 0.5;
    let with_band = firmware_matches_host("deadband", &spec);
    spec.header.yaw_deadband_deg = 0.0;
    let tr = trace::synthetic_trace(7, 2400, 3);
    let without = host_commands(&build_blob(&spec).unwrap(), &tr);
    let changed = with_band
        .iter()
        .zip(&without)
        .filter(|(a, b)| a.yaw_bits != b.yaw_bits)
        .count();
    assert!(
        changed > 100,
        "the dead band changed only {changed} of {} commands",
        without.len()
    );
    eprintln!(
        "the 0.5 deg dead band changed {changed} of {} commands",
        without.len()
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
    let _g = FIRMWARE.lock().unwrap_or_else(|e| e.into_inner());
    let elf = build_firmware("firmware", &[], &p, &t).expect("firmware builds");
    let (code, out) = run_qemu(&elf, Duration::from_secs(60)).unwrap();
    assert_eq!(code, 2, "output: {out}");
    assert!(out.contains("ERROR policy rejected"));
}

#[test]
fn firmware_refuses_a_del_surrogate_blob_with_exit_code_5() {
    let (p, t, _, _) = inputs("surrogate");
    let surrogate =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sim/data/del_surrogate.bin");
    std::fs::copy(surrogate, &p).unwrap();
    let _g = FIRMWARE.lock().unwrap_or_else(|e| e.into_inner());
    let elf = build_firmware("firmware", &[], &p, &t).expect("firmware builds");
    let (code, out) = run_qemu(&elf, Duration::from_secs(60)).unwrap();
    assert_eq!(code, 5, "output: {out}");
    assert!(out.contains("ERROR not a yaw policy"));
}
