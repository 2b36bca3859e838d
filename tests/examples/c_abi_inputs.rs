//! Writes the inputs of the firmware and C ABI runs without the trainer: the synthetic
//! paper-sized policy (`trainer export --synthetic --seed SEED`, same bytes) and the fault
//! trace (`trainer scada-trace`, seed 7, 2,400 samples, 3 turbines, same bytes).
//! Run: `cargo run -p wakesteer-tests --example c_abi_inputs -- DIR [SEED]`; writes
//! DIR/policy.bin and DIR/trace.bin.

use std::path::PathBuf;
use wakesteer_export::{build_blob, synthetic, trace};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().expect("usage: c_abi_inputs DIR [SEED]"));
    let seed: u64 = args.next().map_or(1, |s| s.parse().expect("seed"));
    std::fs::create_dir_all(&dir).expect("create DIR");
    let blob = build_blob(&synthetic::paper_synthetic_policy(seed)).expect("valid blob");
    std::fs::write(dir.join("policy.bin"), blob).expect("write policy.bin");
    let tr = trace::synthetic_trace(7, 2400, 3);
    std::fs::write(dir.join("trace.bin"), tr.to_bytes()).expect("write trace.bin");
}
