//! Writes the inputs of the firmware measurements (scripts/measure-firmware.sh) without the
//! trainer (so without libtorch): the synthetic paper-sized policy (the bytes of `trainer
//! export --synthetic --seed SEED`) and the fault trace (the bytes of `trainer scada-trace`:
//! seed 7, 2,400 samples, 3 turbines).
//! Run: `cargo run -p wakesteer-tests --example firmware_inputs -- DIR [SEED]`; writes
//! DIR/policy.bin and DIR/trace.bin.

use std::path::PathBuf;
use wakesteer_export::{build_blob, synthetic, trace};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().expect("usage: firmware_inputs DIR [SEED]"));
    let seed: u64 = args.next().map_or(1, |s| s.parse().expect("seed"));
    std::fs::create_dir_all(&dir).expect("create DIR");
    let blob = build_blob(&synthetic::paper_synthetic_policy(seed)).expect("valid blob");
    std::fs::write(dir.join("policy.bin"), blob).expect("write policy.bin");
    let tr = trace::synthetic_trace(7, 2400, 3);
    std::fs::write(dir.join("trace.bin"), tr.to_bytes()).expect("write trace.bin");
}
