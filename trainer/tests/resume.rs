//! A run killed after a checkpoint and resumed with `--resume` ends with the same policy bits
//! and the same metrics (but wall-clock throughput) as an uninterrupted run.

mod common;

use common::{metrics_without_throughput, tiny};
use std::path::PathBuf;
use wakesteer_trainer::train::train_steps;

#[test]
fn resume_after_a_kill_continues_the_same_run() {
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let cfg = tiny(&root.join("boxes"));
    let (a, b) = (root.join("a"), root.join("b"));
    assert_eq!(
        train_steps(&cfg, "tiny", &a, 30, false)
            .unwrap()
            .resumed_from,
        None
    );
    // "Killed" at step 16: the last checkpoint is the one at step 12 (episode boundary).
    train_steps(&cfg, "tiny", &b, 16, false).unwrap();
    assert!(b.join("checkpoint/state.toml").exists());
    let resumed = train_steps(&cfg, "tiny", &b, 30, true).unwrap();
    assert_eq!(
        resumed.resumed_from,
        Some(12),
        "must continue from the checkpoint, not restart"
    );
    let pa = std::fs::read(a.join("policy.bin")).unwrap();
    let pb = std::fs::read(b.join("policy.bin")).unwrap();
    assert_eq!(pa, pb, "policies differ after resume");
    assert_eq!(
        metrics_without_throughput(&a),
        metrics_without_throughput(&b)
    );
    let ca = std::fs::read_to_string(a.join("checkpoint/state.toml")).unwrap();
    let cb = std::fs::read_to_string(b.join("checkpoint/state.toml")).unwrap();
    assert_eq!(ca, cb, "last checkpoints differ");
    // The training curves were drawn.
    assert!(std::fs::metadata(a.join("training.png"))
        .map(|m| m.len() > 1000)
        .unwrap_or(false));
    let _ = std::fs::remove_dir_all(&root);
}
