//! Writes the v1 fixtures in `tests/fixtures/v1/`: two small format-v1 blobs and, for them
//! and for the first study's trained `paper-dmax-20.bin` (a copy of
//! `reports/paper-first-study/policies/dmax-20.bin`), every command the runtime gives
//! over the first 1,000 samples of the fault trace (seed 7, 3 turbines).
//!
//! The committed files were written by the format-v1 runtime (commit 7c81492). Do not
//! regenerate them to make a test pass: `tests/tests/v1_compat.rs` checks that today's
//! runtime still gives those bits, which is only a check while the bits are the old code's.
//! Run: `cargo run -p wakesteer-tests --example v1_fixtures -- tests/fixtures/v1`.

use std::path::PathBuf;
use wakesteer_export::{encode_v1_unchecked, synthetic, trace, ActionMode};
use wakesteer_tests::{host_commands, write_command_bits, FIXTURE_TRACE_SAMPLES};

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).expect("usage: v1_fixtures DIR"));
    let tr = trace::synthetic_trace(7, FIXTURE_TRACE_SAMPLES, 3);

    let setpoint = synthetic::synthetic_policy(17, 3, &[16, 8]);
    let mut yaw_change = synthetic::synthetic_policy(18, 3, &[16, 8]);
    yaw_change.header.action_mode = ActionMode::YawChange as u8;
    yaw_change.header.yaw_min_deg = -12.0;
    yaw_change.header.yaw_max_deg = 25.0;
    yaw_change.header.window_len = 8;
    for (name, spec) in [
        ("small-setpoint", &setpoint),
        ("small-yaw-change", &yaw_change),
    ] {
        // Since format v2 the v1 writer is `encode_v1_unchecked` (it reproduces the committed
        // blobs byte for byte, `tests/tests/v1_compat.rs`); at 7c81492 it was `build_blob`.
        let blob = encode_v1_unchecked(spec).expect("valid blob");
        std::fs::write(dir.join(format!("{name}.bin")), &blob).unwrap();
        let cmds = host_commands(&blob, &tr);
        std::fs::write(
            dir.join(format!("{name}.commands")),
            write_command_bits(3, &cmds),
        )
        .unwrap();
    }
    let shipped = std::fs::read(dir.join("paper-dmax-20.bin")).unwrap();
    let cmds = host_commands(&shipped, &tr);
    std::fs::write(
        dir.join("paper-dmax-20.commands"),
        write_command_bits(3, &cmds),
    )
    .unwrap();
}
