//! A run killed after a checkpoint and resumed with `--resume` ends with the same policy bits
//! and the same metrics (but wall-clock throughput) as an uninterrupted run.

mod common;

use common::{metrics_without_throughput, tiny, tiny_lagrangian};
use std::path::PathBuf;
use wakesteer_trainer::train::train_steps;

/// Training draws from libtorch's global generator: runs in one process must not overlap.
static TORCH_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn resume_after_a_kill_continues_the_same_run() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    resumes_bit_for_bit("penalty", tiny);
}

/// The Lagrangian method's extra state (cost critics, their Adam moments, the buffers'
/// costs, the multiplier) survives the kill too, and its metrics carry lambda.
#[test]
fn a_lagrangian_run_resumes_bit_for_bit_and_logs_lambda() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let dir = resumes_bit_for_bit("lagrangian", tiny_lagrangian);
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(",lambda,cost,cost_q"), "{header}");
    let last = text.lines().last().unwrap();
    let lambda: f64 = last.split(',').rev().nth(2).unwrap().parse().unwrap();
    assert!(lambda > 0.0 && lambda < 0.5, "lambda {lambda} in {last}");
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// `lagrangian.export = "best_probe"`: the run exports the best feasible episode's policy
/// (kept in `best_policy.bin`, the last snapshot in `last_policy.bin`), and the best score
/// survives the kill (the resumed run exports the same bytes).
#[test]
fn the_best_feasible_probe_episode_is_exported_and_resumed() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let dir = resumes_bit_for_bit("best-probe", |cache| {
        let mut c = tiny_lagrangian(cache);
        c.lagrangian.export = wakesteer_trainer::config::PolicyExport::BestProbe;
        // The tiny farm's Delta stays near 0: every scored episode is feasible.
        c.lagrangian.export_cost_max = 10.0;
        c
    });
    let best = std::fs::read(dir.join("best_policy.bin")).unwrap();
    assert_eq!(std::fs::read(dir.join("policy.bin")).unwrap(), best);
    assert!(dir.join("last_policy.bin").exists());
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// `lagrangian.cost_pooling = "max"`: the multiplier takes the worst environment's cost of
/// each step (here every environment's: no probes); it resumes bit for bit, its first
/// measured cost is at least the mean-pooled run's (the same first step), and it changes
/// what the multiplier does.
#[test]
fn a_worst_box_pooled_multiplier_resumes_bit_for_bit_and_reads_at_least_the_mean() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    fn no_probes(cache: &std::path::Path) -> wakesteer_trainer::config::Config {
        let mut c = tiny_lagrangian(cache);
        c.lagrangian.probe_envs = 0;
        c
    }
    let dir = resumes_bit_for_bit("max-pooling", |cache| {
        let mut c = no_probes(cache);
        c.lagrangian.cost_pooling = wakesteer_trainer::config::CostPooling::Max;
        c
    });
    let mean_dir = dir.parent().unwrap().join("mean");
    let cfg = no_probes(&dir.parent().unwrap().join("boxes"));
    train_steps(&cfg, "tiny", &mean_dir, 30, false).unwrap();
    let column = |d: &std::path::Path, name: &str| -> Vec<f64> {
        let text = std::fs::read_to_string(d.join("metrics.csv")).unwrap();
        let mut lines = text.lines();
        let c = lines
            .next()
            .unwrap()
            .split(',')
            .position(|h| h == name)
            .unwrap();
        lines
            .map(|l| l.split(',').nth(c).unwrap().parse().unwrap())
            .collect()
    };
    let (cost_max, cost_mean) = (column(&dir, "cost"), column(&mean_dir, "cost"));
    assert!(
        cost_max[0] >= cost_mean[0],
        "{} < {}",
        cost_max[0],
        cost_mean[0]
    );
    assert_ne!(cost_max, cost_mean, "the pooling changed nothing");
    assert_ne!(column(&dir, "lambda"), column(&mean_dir, "lambda"));
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// `[validation]`: snapshots every few steps, each evaluated through the runtime on two
/// validation boxes; `policy.bin` is the chosen candidate's bytes, the choice follows the
/// rule from `validation.csv`'s scores, and a resumed run writes the same snapshots,
/// scores and policy.
#[test]
fn a_validated_run_exports_its_best_validated_snapshot_and_resumes_bit_for_bit() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let dir = resumes_bit_for_bit("validated", |cache| {
        let mut c = tiny_lagrangian(cache);
        c.lagrangian.export = wakesteer_trainer::config::PolicyExport::BestProbe;
        c.lagrangian.export_cost_max = 10.0;
        c.validation.boxes = 2;
        c.validation.box_seed = 50;
        c.validation.snapshot_every = 6;
        c.validation.duration_s = 200.0;
        c.validation.analysis_from_s = 100.0;
        c
    });
    let b = dir.parent().unwrap().join("b");
    let names: Vec<String> = std::fs::read_dir(dir.join("candidates"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut names = names;
    names.sort();
    // Learning starts at step 8: snapshots at 12, 18, 24 and 30.
    assert_eq!(
        names,
        [
            "step-0000012.bin",
            "step-0000018.bin",
            "step-0000024.bin",
            "step-0000030.bin"
        ]
    );
    let csv = std::fs::read_to_string(dir.join("validation.csv")).unwrap();
    assert_eq!(
        csv,
        std::fs::read_to_string(b.join("validation.csv")).unwrap()
    );
    // 4 snapshots, the last policy and the best probe episode's, on 2 boxes each.
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 6 * 2, "{csv}");
    // Per candidate: its name, (gain, within) per box, and whether it was chosen.
    type Scores = (String, Vec<(f64, f64)>, bool);
    let mut per: Vec<Scores> = Vec::new();
    for r in &rows {
        let (gain, within): (f64, f64) = (r[2].parse().unwrap(), r[4].parse().unwrap());
        assert!(gain.is_finite() && (0.0..=1.0).contains(&within), "{r:?}");
        match per.iter_mut().find(|p| p.0 == r[0]) {
            Some(p) => p.1.push((gain, within)),
            None => per.push((r[0].to_string(), vec![(gain, within)], r[8] == "true")),
        }
    }
    let chosen: Vec<&Scores> = per.iter().filter(|p| p.2).collect();
    assert_eq!(chosen.len(), 1, "{csv}");
    let mean = |v: &[(f64, f64)]| v.iter().map(|x| x.0).sum::<f64>() / v.len() as f64;
    let worst = |v: &[(f64, f64)]| v.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    let feasible: Vec<_> = per.iter().filter(|p| worst(&p.1) >= 0.95).collect();
    if !feasible.is_empty() {
        assert!(worst(&chosen[0].1) >= 0.95);
        // Printed to 6 decimals: compare at that precision.
        for p in feasible {
            assert!(mean(&p.1) <= mean(&chosen[0].1) + 1e-6, "{csv}");
        }
    }
    let chosen_blob = match chosen[0].0.as_str() {
        "last" => dir.join("last_policy.bin"),
        "best_probe" => dir.join("best_policy.bin"),
        step => dir.join("candidates").join(format!("{step}.bin")),
    };
    assert_eq!(
        std::fs::read(dir.join("policy.bin")).unwrap(),
        std::fs::read(chosen_blob).unwrap()
    );
    assert!(dir.join("validation.md").exists());
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// `lagrangian.critic_sees_cost`: the critics read the measured cost too (one more input
/// column, the buffers' costs before each step): it trains, resumes bit for bit, and
/// changes what is learnt (the policy differs from the same run without it).
#[test]
fn critics_that_see_the_cost_train_and_resume_bit_for_bit() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let dir = resumes_bit_for_bit("critic-cost", |cache| {
        let mut c = tiny_lagrangian(cache);
        c.lagrangian.critic_sees_cost = true;
        c
    });
    let plain = dir.parent().unwrap().join("plain");
    let cfg = tiny_lagrangian(&dir.parent().unwrap().join("boxes"));
    train_steps(&cfg, "tiny", &plain, 30, false).unwrap();
    assert_ne!(
        std::fs::read(dir.join("policy.bin")).unwrap(),
        std::fs::read(plain.join("policy.bin")).unwrap(),
        "the cost input must reach the critics"
    );
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// `train.overlap_updates` (the environments step while the agents update): a Lagrangian
/// run trains, resumes bit for bit, gives the same bits with one or two worker threads, and
/// is not the sequential loop's run (its updates see the buffer one vector step earlier).
#[test]
fn an_overlapped_run_resumes_bit_for_bit_and_ignores_the_thread_count() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let overlapped = |cache: &std::path::Path| {
        let mut c = tiny_lagrangian(cache);
        c.train.overlap_updates = true;
        c
    };
    let dir = resumes_bit_for_bit("overlap", overlapped);
    let root = dir.parent().unwrap().to_path_buf();
    let mut cfg = overlapped(&root.join("boxes"));
    cfg.train.threads = 2;
    cfg.train.torch_threads = 2;
    let two = root.join("two-threads");
    train_steps(&cfg, "tiny", &two, 30, false).unwrap();
    assert_eq!(
        std::fs::read(dir.join("policy.bin")).unwrap(),
        std::fs::read(two.join("policy.bin")).unwrap(),
        "the thread count changed an overlapped run"
    );
    assert_eq!(
        metrics_without_throughput(&dir),
        metrics_without_throughput(&two)
    );
    let sequential = root.join("sequential");
    train_steps(
        &tiny_lagrangian(&root.join("boxes")),
        "tiny",
        &sequential,
        30,
        false,
    )
    .unwrap();
    assert_ne!(
        metrics_without_throughput(&dir),
        metrics_without_throughput(&sequential),
        "the overlapped loop must be the one that ran"
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// `train.warm_start_static_boxes`: the run searches static settings on its training boxes
/// (never the evaluation box), starts its actors at the best one under the margin, writes
/// the search to `warm_start.csv` and to the box cache (a second run with the same farm and
/// limit reads it from there), and resumes bit for bit (from its checkpoint, without a
/// second search).
#[test]
fn a_static_warm_start_searches_training_boxes_and_resumes_bit_for_bit() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let make = |cache: &std::path::Path| {
        let mut c = tiny_lagrangian(cache);
        c.train.warm_start_static_boxes = 2;
        c.train.warm_start_static_grid_deg = [30.0, 30.0];
        c.sac.alpha_init = 0.01;
        c
    };
    let dir = resumes_bit_for_bit("static-warm-start", make);
    let text = std::fs::read_to_string(dir.join("warm_start.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 9, "a 30 deg grid over +-30 deg: {text}");
    let chosen: Vec<&Vec<f64>> = rows.iter().filter(|r| r[4] == 1.0).collect();
    assert_eq!(chosen.len(), 1, "{text}");
    let (limit, best) = (0.9 * 10.0, chosen[0]);
    assert!(best[3] <= limit, "{text}");
    for r in rows.iter().filter(|r| r[3] <= limit) {
        assert!(r[2] <= best[2], "{r:?} beats the chosen {best:?}");
    }
    // The second run (same farm, boxes and limit) took the search from the box cache.
    let b = dir.parent().unwrap().join("b");
    assert_eq!(
        std::fs::read_to_string(b.join("warm_start.csv")).unwrap(),
        text
    );
    let cached = std::fs::read_dir(dir.parent().unwrap().join("boxes"))
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            n.to_string_lossy().starts_with("warm-start-search-")
        })
        .count();
    assert_eq!(cached, 1);
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

fn resumes_bit_for_bit(
    name: &str,
    make: fn(&std::path::Path) -> wakesteer_trainer::config::Config,
) -> PathBuf {
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-resume-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let cfg = make(&root.join("boxes"));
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
    if name == "penalty" {
        let _ = std::fs::remove_dir_all(&root);
    }
    a
}

/// `warm_start::prepare` (what a study runs before its runs start) searches several limits in
/// one process, sharing the settings already simulated, and gives each limit the same search
/// file as searching it alone.
#[test]
fn prepared_warm_starts_equal_searches_done_alone() {
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-warm-prepare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let make = |cache: &std::path::Path, dmax: f64| {
        let mut c = tiny_lagrangian(cache);
        c.env.delta_max = wakesteer_trainer::config::DeltaMax::Pct(dmax);
        c.train.warm_start_static_boxes = 2;
        c.train.warm_start_static_grid_deg = [30.0, 15.0];
        c
    };
    let (both, alone) = (root.join("both"), root.join("alone"));
    // The boxes once, copied: the searches then differ only in what they share.
    let _ = wakesteer_trainer::train::pool_box(&make(&both, 5.0), 1).unwrap();
    let _ = wakesteer_trainer::train::pool_box(&make(&both, 5.0), 2).unwrap();
    std::fs::create_dir_all(&alone).unwrap();
    for e in std::fs::read_dir(&both).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), alone.join(e.file_name())).unwrap();
    }
    wakesteer_trainer::warm_start::prepare(&[make(&both, 5.0), make(&both, 1.0)], 2).unwrap();
    wakesteer_trainer::warm_start::prepare(&[make(&alone, 1.0)], 2).unwrap();
    let searches = |d: &std::path::Path| -> Vec<(String, String)> {
        let mut v: Vec<(String, String)> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with("warm-start-search-")
            })
            .map(|e| {
                (
                    e.file_name().to_string_lossy().into_owned(),
                    std::fs::read_to_string(e.path()).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let (b, a) = (searches(&both), searches(&alone));
    assert_eq!(b.len(), 2, "one search per limit");
    assert_eq!(a.len(), 1);
    assert!(
        b.contains(&a[0]),
        "the 1 pp search differs when shared: {b:?} vs {a:?}"
    );
    let _ = std::fs::remove_dir_all(&root);
}
