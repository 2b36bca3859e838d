//! `trainer eval` on a small box with a synthetic policy: both DEL estimators are reported,
//! the time series' status columns are the controllers' real statuses (warming up while the
//! sliding windows fill, then ok), the figures are written, and a training-pool box seed is
//! refused.

use std::sync::Arc;
use wakesteer_export::{build_blob, synthetic, PolicySpec, Provenance};
use wakesteer_sim::pool::BoxSpec;
use wakesteer_trainer::config::Config;
use wakesteer_trainer::env::header_for;
use wakesteer_trainer::eval::{check_unseen_box, evaluate};

#[test]
fn eval_reports_both_estimators_and_the_real_controller_status() {
    let mut cfg = Config::default();
    cfg.env.window_len = 5;
    cfg.env.surrogate =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../sim/data/del_surrogate.bin").into();
    let dir = std::env::temp_dir().join(format!("wakesteer-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut spec: PolicySpec = synthetic::synthetic_policy(3, 3, &[16, 16]);
    spec.header = header_for(
        &cfg.env,
        Provenance {
            source: wakesteer_export::Source::Trained,
            config_hash: 0,
            seed: 3,
            train_steps: 0,
            delta_max_pct: Some(20.0),
        },
    );
    let policy = dir.join("policy.bin");
    std::fs::write(&policy, build_blob(&spec).unwrap()).unwrap();
    let turb = BoxSpec::small(10.0, 0.05).generate(4).shared();
    let out = dir.join("eval");
    let s = evaluate(&cfg, &policy, Arc::clone(&turb), 400.0, 200.0, &out).unwrap();
    assert_eq!(s.analysis_steps, 21);
    assert!(s.spin_up_s >= 600.0);
    for est in [&s.rainflow, &s.surrogate] {
        assert_eq!(est.del_change.len(), 3);
        assert!(est.delta_p5 <= est.delta_pct_mean && est.delta_pct_mean <= est.delta_p95);
        assert!((0.0..=1.0).contains(&est.within_limit));
    }
    // The controllers warm up for window_len - 1 steps; faults never happen on clean data.
    assert_eq!(s.non_ok_steps, 4);
    let text = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let cols: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in [
        "del_rainflow_agent_0",
        "del_rainflow_baseline_2",
        "status_1",
        "delta_rainflow_pct",
    ] {
        assert!(cols.contains(&c), "no column {c}");
    }
    let st = cols.iter().position(|c| *c == "status").unwrap();
    let status: Vec<String> = lines
        .map(|l| l.split(',').nth(st).unwrap().to_string())
        .collect();
    assert!(status[..4].iter().all(|s| s == "warming_up"), "{status:?}");
    assert!(status[4..].iter().all(|s| s == "ok"), "{status:?}");
    for f in ["eval.png", "del_timeseries.png", "del_histogram.png"] {
        assert!(out.join(f).metadata().unwrap().len() > 1000, "{f}");
    }
    let md = s.markdown(&out, Some(1000), 400.0, 200.0, &cfg);
    assert!(md.contains("rainflow (load model)") && md.contains("within Delta_max"));
    // Box seeds 1..=60 are the paper config's training pool.
    assert!(matches!(
        check_unseen_box(&cfg, 60),
        Err(wakesteer_trainer::Error::Usage(m)) if m.contains("training pool")
    ));
    assert!(check_unseen_box(&cfg, 1000).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}
