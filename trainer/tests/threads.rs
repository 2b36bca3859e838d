//! The thread counts are speed settings only: one, two or three worker threads (environments
//! stepped in parallel) and one or two libtorch threads (the batched update's operations)
//! give the same policy bits and the same metrics.

mod common;

use common::{metrics_without_throughput, tiny};
use std::path::PathBuf;
use wakesteer_trainer::train::train_steps;

/// Training draws from libtorch's global generator: runs in one process must not overlap.
static TORCH_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn thread_count_does_not_change_the_result() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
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
        assert!(p == p1, "policy with {threads} differs from 1 thread");
        assert_eq!(m, m1, "metrics with {threads} differ from 1 thread");
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// The keys added for the constraint methods and the yaw path, spelled out at their
/// defaults, change no bit of the paper's method: same policy blob (config hash included)
/// and metrics as a config that does not name them.
#[test]
fn new_keys_at_their_defaults_train_the_same_bits() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-newkeys-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let plain = tiny(&root.join("boxes"));
    let text = format!(
        "{}\n",
        toml::to_string(&plain).unwrap().replace(
            "[train]\n",
            "[train]\nconstraint = \"penalty\"\npenalty_scale = 1.0\nyaw_travel_cost = 0.0\n\
             warm_start_static_boxes = 0\nwarm_start_static_margin = 0.9\n\
             warm_start_static_grid_deg = [5.0, 1.0]\noverlap_updates = false\n"
        )
    );
    let text = text.replace("[env]\n", "[env]\nyaw_deadband_deg = 0.0\n");
    // `[lagrangian]` is only written when it differs from its defaults.
    let text = if text.contains("[lagrangian]\n") {
        text.replace(
            "[lagrangian]\n",
            "[lagrangian]\nki_below_target = 0.0\ncost_pooling = \"mean\"\n",
        )
    } else {
        format!("{text}\n[lagrangian]\nki_below_target = 0.0\ncost_pooling = \"mean\"\n")
    };
    // `[validation]` is off with no boxes, whatever else it says.
    let text = format!("{text}\n[validation]\nboxes = 0\nwithin_min = 0.95\n");
    let spelled = wakesteer_trainer::config::Config::from_toml(&text).unwrap();
    assert_eq!(spelled, plain);
    let (a, b) = (root.join("plain"), root.join("spelled"));
    train_steps(&plain, "tiny", &a, 30, false).unwrap();
    train_steps(&spelled, "tiny", &b, 30, false).unwrap();
    let same = std::fs::read(a.join("policy.bin")).unwrap()
        == std::fs::read(b.join("policy.bin")).unwrap();
    assert!(same, "the policy blobs differ");
    assert_eq!(
        metrics_without_throughput(&a),
        metrics_without_throughput(&b)
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// `lagrangian.cost_gamma` reaches the cost critics: a Lagrangian run with another cost
/// discount trains other bits (it was once read and validated but never applied).
#[test]
fn the_cost_discount_is_applied_to_the_cost_critics() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-costgamma-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let same_as_gamma = common::tiny_lagrangian(&root.join("boxes"));
    let mut short = same_as_gamma.clone();
    short.lagrangian.cost_gamma = 0.5;
    let mut spelled = same_as_gamma.clone();
    spelled.lagrangian.cost_gamma = same_as_gamma.sac.gamma;
    let (a, b, c) = (root.join("a"), root.join("b"), root.join("c"));
    for (cfg, dir) in [(&same_as_gamma, &a), (&short, &b), (&spelled, &c)] {
        train_steps(cfg, "tiny", dir, 30, false).unwrap();
    }
    let lambda_cols = |d: &std::path::Path| -> Vec<String> {
        metrics_without_throughput(d)
            .iter()
            .map(|l| l.rsplit(',').next().unwrap().to_string())
            .collect()
    };
    // The critics' cost estimate (last column, Q_c x (1 - cost_gamma)) follows the discount.
    assert_ne!(
        lambda_cols(&a),
        lambda_cols(&b),
        "cost_gamma 0.5 changed nothing"
    );
    // cost_gamma = sac.gamma spelled out is the default (0) in every column but the
    // config hash.
    assert_eq!(
        metrics_without_throughput(&a),
        metrics_without_throughput(&c)
    );
    let _ = std::fs::remove_dir_all(&root);
}
