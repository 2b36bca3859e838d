//! The environment's observations are the runtime's: a runtime `Controller` fed the same
//! SCADA samples (global wind speed and direction, own yaw) produces, bit for bit, the action
//! that the same actor gives on the environment's observation. Agents' and baseline farms run
//! in lock-step on one box; with zero actions the two farms are identical.

use std::sync::Arc;
use wakesteer_export::runtime::{Controller, Policy, ScadaSample};
use wakesteer_export::{build_blob, synthetic, AlignedBytes, PolicySpec, Provenance};
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::pool::BoxSpec;
use wakesteer_sim::{BoxGrid, FarmModels};
use wakesteer_trainer::config::EnvConfig;
use wakesteer_trainer::env::{farm_config, header_for, FarmEnv};

fn setup() -> (EnvConfig, FarmEnv) {
    let mut cfg = EnvConfig {
        window_len: 5,
        warmup_steps: 3,
        ..EnvConfig::default()
    };
    cfg.surrogate = concat!(env!("CARGO_MANIFEST_DIR"), "/../sim/data/del_surrogate.bin").into();
    let grid = BoxGrid {
        nx: 1024,
        ny: 32,
        nz: 32,
        dx: 3.0,
        dy: 8.0,
        dz: 8.0,
    };
    let turb = BoxSpec {
        grid,
        ..BoxSpec::paper(10.0, 0.05)
    }
    .generate(2)
    .shared();
    let models = Arc::new(FarmModels::new(&farm_config(&cfg), 1));
    let sur = Arc::new(DelSurrogate::open(std::path::Path::new(&cfg.surrogate)).unwrap());
    let env = FarmEnv::new(&cfg, turb, models, sur);
    (cfg, env)
}

#[test]
fn observations_match_the_runtime_controller_bit_for_bit() {
    let (cfg, mut env) = setup();
    let mut spec: PolicySpec = synthetic::synthetic_policy(5, 3, &[16, 16]);
    spec.header = header_for(
        &cfg,
        Provenance {
            source: 1,
            config_hash: 0,
            seed: 5,
            train_steps: 0,
            delta_max_pct: None,
        },
    );
    let blob = AlignedBytes::new(&build_blob(&spec).unwrap());
    let policy = Policy::from_bytes(blob.as_bytes()).unwrap();
    let mut ctrls: Vec<Controller> = (0..3)
        .map(|t| Controller::new(&policy, t).unwrap())
        .collect();
    // The controllers start after the warm-up and see the samples of the steps that follow;
    // the windows hold `window_len` samples, so after that many steps both sides have
    // forgotten the warm-up and must agree exactly.
    let mut obs = env.reset();
    let actions = [0.5f32, -0.3, 0.0];
    for k in 0..12 {
        let r = env.step(&actions);
        let (ws, wd) = FarmEnv::global_wind(env.agents_farm());
        for (t, c) in ctrls.iter_mut().enumerate() {
            let yaw = env.agents_farm().turbines()[t].actuator.yaw_deg;
            let cmd = c.step(&ScadaSample {
                wind_speed_ms: ws as f32,
                wind_direction_deg: wd as f32,
                yaw_offset_deg: yaw as f32,
            });
            if k >= cfg.window_len {
                let a_env = policy.actor(t as u8).unwrap().forward(&r.obs[t]);
                assert_eq!(
                    cmd.action.to_bits(),
                    a_env.to_bits(),
                    "step {k} turbine {t}"
                );
            }
        }
        obs = r.obs;
        assert!(r.reward.r_total.is_finite() && r.del_agent.iter().all(|d| d.is_finite()));
    }
    assert_eq!(obs.len(), 3);
}

#[test]
fn zero_actions_keep_the_two_farms_identical() {
    let (_, mut env) = setup();
    env.reset();
    for _ in 0..5 {
        let r = env.step(&[0.0, 0.0, 0.0]);
        assert_eq!(r.power_agent_kw, r.power_baseline_kw);
        assert_eq!(r.reward.r_power, 0.0);
        assert_eq!(r.reward.delta_pct, 0.0);
    }
    // Yawing the front turbine changes the agents' farm only.
    let r = (0..20).map(|_| env.step(&[1.0, 0.0, 0.0])).last().unwrap();
    assert!(r.power_agent_kw != r.power_baseline_kw);
    assert_eq!(env.agents_farm().turbines()[0].actuator.yaw_deg, 30.0);
    assert_eq!(env.baseline_farm().turbines()[0].actuator.yaw_deg, 0.0);
}
