//! Any layout, not only the paper's row: a 3 x 3 grid (nine agents) trains, is evaluated
//! through the runtime, and exports one blob per turbine that holds only that turbine's actor.

mod common;

use std::sync::Arc;
use wakesteer_export::{single_turbine_blob, AlignedBytes, Policy};
use wakesteer_sim::pool::BoxSpec;
use wakesteer_trainer::{eval, train};

#[test]
fn a_nine_turbine_grid_trains_evaluates_and_exports_per_turbine() {
    let dir = std::env::temp_dir().join(format!("wakesteer-grid9-{}", std::process::id()));
    let mut cfg = common::tiny(&dir.join("boxes"));
    cfg.env.n_turbines = 9;
    cfg.env.layout = "grid3x3".into();
    cfg.train.total_steps = 40;
    cfg.validate().unwrap();
    let text = toml::to_string(&cfg).unwrap();
    let policy = train::train(&cfg, &text, &dir.join("run"), false).unwrap();
    let metrics = std::fs::read_to_string(dir.join("run/metrics.csv")).unwrap();
    assert!(metrics.lines().next().unwrap().contains("del_agent_8"));

    let turb = BoxSpec::small(10.0, 0.05).generate(77).shared();
    let s = eval::evaluate(
        &cfg,
        &policy,
        Arc::clone(&turb),
        100.0,
        50.0,
        &dir.join("eval"),
    )
    .unwrap();
    assert_eq!(s.mean_yaw_deg.len(), 9);
    assert_eq!(s.rainflow.del_change.len(), 9);
    assert!(s.power_gain.is_finite());

    let bytes = AlignedBytes::read(&policy).unwrap();
    let farm = Policy::from_bytes(bytes.as_bytes()).unwrap();
    assert_eq!(farm.actors().len(), 9);
    let one = AlignedBytes::new(&single_turbine_blob(&farm, 7).unwrap());
    let one = Policy::from_bytes(one.as_bytes()).unwrap();
    assert_eq!(one.actors().len(), 1);
    assert_eq!(one.actors()[0].turbine, 7);
    assert_eq!(one.header().n_turbines, 9);
    let _ = std::fs::remove_dir_all(&dir);
}
