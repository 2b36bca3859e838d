//! `trainer eval` on a small box with a synthetic policy: both DEL estimators are reported,
//! the time series' status columns are the controllers' real statuses (warming up while the
//! sliding windows fill, then ok), the figures are written, the yaw activity of both farms
//! agrees with the yaw in the time series and reaches `summary.toml` and `summary.md`, and a
//! training-pool box seed is refused.

use std::sync::Arc;
use wakesteer_env::config::Config;
use wakesteer_env::env::header_for;
use wakesteer_env::eval::{check_unseen_box, evaluate, yaw_activity, EvalSummary};
use wakesteer_export::{build_blob, synthetic, PolicySpec, Provenance};
use wakesteer_sim::pool::BoxSpec;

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

    // Yaw activity: one entry per turbine; the greedy baseline holds zero offset.
    let y = &s.yaw;
    assert_eq!(y.turbines.len(), 3);
    assert!(
        (y.hours - 21.0 * 10.0 / 3600.0).abs() < 1e-12,
        "{}",
        y.hours
    );
    assert!((y.max_travel_deg_per_h, y.max_reversals_per_h) == (90.0, 12.0));
    for t in &y.turbines {
        assert_eq!(t.baseline, Default::default(), "the baseline does not yaw");
        // The drive moves at its rate when it moves: duty is travel over rate x time (up to
        // sub-threshold steps), and travel can never exceed the rate.
        let a = &t.agents;
        assert!(a.travel_deg_per_h <= cfg.env.yaw_rate_deg_s * 3600.0 + 1e-9);
        let duty = a.travel_deg_per_h / (cfg.env.yaw_rate_deg_s * 3600.0);
        assert!((a.duty - duty).abs() < 1e-3, "{a:?}");
        assert_eq!(t.agents_within_limits, a.within_limits());
    }
    assert!(
        y.turbines.iter().any(|t| t.agents.travel_deg_per_h > 0.0),
        "a random policy yaws: {y:?}"
    );
    // The same travel and reversals from the time series' yaw (printed to 0.001 deg),
    // starting from the sample before the analysis region (t = 190 s).
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut rows = ts.lines();
    let head: Vec<&str> = rows.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = rows
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    for (i, t) in y.turbines.iter().enumerate() {
        let c = head
            .iter()
            .position(|h| *h == format!("yaw_deg_{i}"))
            .unwrap();
        let yaw: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] >= 190.0)
            .map(|r| r[c])
            .collect();
        assert_eq!(yaw.len(), 22);
        let a = yaw_activity(&yaw, 10.0, cfg.env.yaw_rate_deg_s);
        // 21 rounding errors of at most 0.001 deg over 0.0583 h.
        assert!(
            (a.travel_deg_per_h - t.agents.travel_deg_per_h).abs() < 0.4,
            "turbine {i}: {a:?} against {:?}",
            t.agents
        );
    }
    let toml_text = std::fs::read_to_string(out.join("summary.toml")).unwrap();
    assert!(toml_text.contains("[yaw]") && toml_text.contains("travel_deg_per_h"));
    let back: EvalSummary = toml::from_str(&toml_text).unwrap();
    assert_eq!(&back.yaw, y);
    assert!(md.contains("Yaw activity over the analysis region") && md.contains("| 2 |"));
    // A summary written before yaw activity was recorded still reads (empty activity).
    let old = toml_text[..toml_text.find("[yaw]").unwrap()].to_string();
    let back: EvalSummary = toml::from_str(&old).unwrap();
    assert!(back.yaw.turbines.is_empty());
    // Box seeds 1..=60 are the paper config's training pool.
    assert!(matches!(
        check_unseen_box(&cfg, 60),
        Err(wakesteer_env::Error::Usage(m)) if m.contains("training pool")
    ));
    assert!(check_unseen_box(&cfg, 1000).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}
