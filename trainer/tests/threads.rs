//! The thread counts are speed settings only: one, two or three worker threads (environments
//! stepped in parallel) and one or two libtorch threads (the batched update's operations)
//! give the same policy bits and the same metrics.

mod common;

use common::{metrics_without_throughput, tiny};
use std::path::PathBuf;
use wakesteer_trainer::train::train_steps;

#[test]
fn thread_count_does_not_change_the_result() {
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-threads-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut cfg = tiny(&root.join("boxes"));
    let mut runs = Vec::new();
    for (threads, torch_threads) in [(1usize, 1), (2, 1), (3, 1), (2, 2)] {
        cfg.train.threads = threads;
        cfg.train.torch_threads = torch_threads;
        let dir = root.join(format!("t{threads}-{torch_threads}"));
        train_steps(&cfg, "tiny", &dir, 30, false).unwrap();
        runs.push((
            format!("{threads} worker(s), {torch_threads} libtorch thread(s)"),
            std::fs::read(dir.join("policy.bin")).unwrap(),
            metrics_without_throughput(&dir),
        ));
    }
    let (_, p1, m1) = &runs[0];
    assert!(m1.len() > 10, "the run must have logged its steps");
    for (threads, p, m) in &runs[1..] {
        assert_eq!(p, p1, "policy with {threads} differs from 1 thread");
        assert_eq!(m, m1, "metrics with {threads} differ from 1 thread");
    }
    let _ = std::fs::remove_dir_all(&root);
}
