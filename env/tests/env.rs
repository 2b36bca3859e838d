//! The environment's observations are the runtime's: a runtime `Controller` fed the same
//! SCADA samples (global wind speed and direction, own yaw) produces, bit for bit, the action
//! that the same actor gives on the environment's observation. Agents' and baseline farms run
//! in lock-step on one box; with zero actions the two farms are identical.

use std::sync::Arc;
use wakesteer_env::config::{DelEstimator, EnvConfig};
use wakesteer_env::env::{farm_config, header_for, EnvError, FarmEnv};
use wakesteer_export::runtime::{Controller, Policy, ScadaSample};
use wakesteer_export::{build_blob, synthetic, AlignedBytes, PolicySpec, Provenance};
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::pool::BoxSpec;
use wakesteer_sim::{Farm, FarmModels, TurbulenceBox};

fn parts() -> (
    EnvConfig,
    Arc<TurbulenceBox>,
    Arc<FarmModels>,
    Arc<DelSurrogate>,
) {
    let mut cfg = EnvConfig {
        window_len: 5,
        warmup_steps: 3,
        ..EnvConfig::default()
    };
    cfg.surrogate = concat!(env!("CARGO_MANIFEST_DIR"), "/../sim/data/del_surrogate.bin").into();
    let turb = BoxSpec::small(10.0, 0.05).generate(2).shared();
    let models = Arc::new(FarmModels::new(&farm_config(&cfg).unwrap(), 1));
    let sur = Arc::new(DelSurrogate::open(std::path::Path::new(&cfg.surrogate)).unwrap());
    (cfg, turb, models, sur)
}

fn setup() -> (EnvConfig, FarmEnv) {
    let (cfg, turb, models, sur) = parts();
    let env = FarmEnv::new(&cfg, turb, models, sur).unwrap();
    (cfg, env)
}

#[test]
fn observations_match_the_runtime_controller_bit_for_bit() {
    let (cfg, mut env) = setup();
    let mut spec: PolicySpec = synthetic::synthetic_policy(5, 3, &[16, 16]);
    spec.header = header_for(
        &cfg,
        Provenance {
            source: wakesteer_export::Source::Trained,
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
        let r = env.step(&actions).unwrap();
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
        let r = env.step(&[0.0, 0.0, 0.0]).unwrap();
        assert_eq!(r.power_agent_kw, r.power_baseline_kw);
        assert_eq!(r.reward.r_power, 0.0);
        assert_eq!(r.reward.delta_pct, 0.0);
    }
    // Yawing the front turbine changes the agents' farm only.
    let r = (0..20)
        .map(|_| env.step(&[1.0, 0.0, 0.0]).unwrap())
        .last()
        .unwrap();
    assert!(r.power_agent_kw != r.power_baseline_kw);
    assert_eq!(env.agents_farm().turbines()[0].actuator.yaw_deg, 30.0);
    assert_eq!(env.baseline_farm().turbines()[0].actuator.yaw_deg, 0.0);
}

/// Every sample in a farm's 10-minute windows is from after the wakes reached the last rotor.
fn windows_hold_developed_flow_only(f: &Farm) -> bool {
    let window = f.config().sensor_window_s;
    f.wakes_arrived_at_s()
        .is_some_and(|t| f.time_s() - window >= t - 1e-9)
        && f.sensor_window_len() as f64 * f.config().dt_s >= window - 1e-9
}

#[test]
fn developed_flow_keeps_the_wake_arrival_out_of_every_del_window() {
    let (cfg, turb, models, sur) = parts();
    let mut env =
        FarmEnv::developed(&cfg, turb.clone(), models.clone(), sur.clone(), true).unwrap();
    env.reset();
    // When the first action is taken: both farms' sensor windows (the surrogate's inputs)
    // start after the wakes' arrival at the last turbine, and the rainflow windows are full
    // of moments recorded after it.
    for f in [env.agents_farm(), env.baseline_farm()] {
        assert!(
            windows_hold_developed_flow_only(f),
            "t {} arrival {:?}",
            f.time_s(),
            f.wakes_arrived_at_s()
        );
    }
    let (a, b) = env.load_window_samples().unwrap();
    assert!(a.iter().chain(&b).all(|&n| n == 6000), "{a:?} {b:?}");
    assert!(env.spin_up_steps() >= 600);
    // Both farms are the same developed flow: Delta starts at 0 for both estimators.
    let r = env.step(&[0.0, 0.0, 0.0]).unwrap();
    assert_eq!(r.surrogate.delta_pct, 0.0);
    assert_eq!(r.rainflow.as_ref().unwrap().delta_pct, 0.0);
    assert_eq!(r.power_agent_kw, r.power_baseline_kw);
    // The old start (fresh farms and a 3-step warm-up) fails the same check.
    let mut fresh = FarmEnv::new(&cfg, turb, models, sur).unwrap();
    fresh.reset();
    assert!(!windows_hold_developed_flow_only(fresh.agents_farm()));
}

#[test]
fn rainflow_estimator_drives_the_reward() {
    let (mut cfg, turb, models, sur) = parts();
    cfg.del_estimator = DelEstimator::Rainflow;
    cfg.delta_max = wakesteer_env::config::DeltaMax::Pct(0.0);
    let mut env = FarmEnv::developed(&cfg, turb, models, sur, true).unwrap();
    env.reset();
    let mut last = None;
    for _ in 0..40 {
        last = Some(env.step(&[1.0, 0.0, 0.0]).unwrap());
    }
    let r = last.unwrap();
    let rf = r.rainflow.as_ref().unwrap();
    assert_eq!(r.reward.delta_pct, rf.delta_pct);
    assert_eq!(r.del_agent, rf.agent);
    assert!(rf.delta_pct != 0.0 && rf.agent.iter().all(|d| d.is_finite() && *d > 0.0));
    if rf.delta_pct > 0.0 {
        assert!(r.reward.r_penalty < 0.0);
    }
}

#[test]
fn a_non_finite_del_estimate_is_an_error_not_a_zero_penalty() {
    use wakesteer_export::{Activation, ActorSpec, LayerSpec};
    let (cfg, turb, models, _) = parts();
    // A 9-1-1 "surrogate" whose output overflows f32 to infinity for any real inflow.
    let mut spec: PolicySpec = synthetic::synthetic_policy(1, 1, &[1]);
    spec.header.input_dim = 9;
    spec.header.kind = wakesteer_export::BlobKind::DelSurrogate;
    spec.actors = vec![ActorSpec {
        turbine: 0,
        layers: vec![
            LayerSpec {
                inputs: 9,
                outputs: 1,
                activation: Activation::Relu,
                weights: vec![1e30; 9],
                bias: vec![0.0],
            },
            LayerSpec {
                inputs: 1,
                outputs: 1,
                activation: Activation::Identity,
                weights: vec![1e30],
                bias: vec![0.0],
            },
        ],
    }];
    let bad = DelSurrogate::from_aligned(AlignedBytes::new(&build_blob(&spec).unwrap())).unwrap();
    let mut env = FarmEnv::new(&cfg, turb, models, Arc::new(bad)).unwrap();
    env.reset();
    match env.step(&[0.0, 0.0, 0.0]) {
        Err(EnvError::NonFiniteDel { estimator, .. }) => assert_eq!(estimator, "surrogate"),
        other => panic!("expected NonFiniteDel, got {:?}", other.map(|r| r.reward)),
    }
}

/// One action mapping: with an asymmetric yaw range (-10..+30 deg, both action modes) the
/// environment's setpoint for an action is the target the runtime's controller converges
/// to for that action, bit for bit (the old environment mapped `a * yaw_limit`, which only
/// agrees for symmetric ranges).
#[test]
fn environment_and_controller_share_the_action_mapping_for_an_asymmetric_range() {
    use wakesteer_env::env::setpoint_for;
    use wakesteer_export::runtime::blob::ActionMode;
    for mode in [ActionMode::Setpoint, ActionMode::YawChange] {
        let mut spec = synthetic::synthetic_policy(5, 1, &[8]);
        spec.header.yaw_min_deg = -10.0;
        spec.header.yaw_max_deg = 30.0;
        spec.header.action_mode = mode as u8;
        spec.header.window_len = 2;
        let blob = AlignedBytes::new(&build_blob(&spec).unwrap());
        let policy = Policy::from_bytes(blob.as_bytes()).unwrap();
        let header = *policy.header();
        let mut ctrl = Controller::new(&policy, 0).unwrap();
        let sample = ScadaSample {
            wind_speed_ms: 9.0,
            wind_direction_deg: 270.0,
            yaw_offset_deg: 0.0,
        };
        let mut last = None;
        for _ in 0..400 {
            let before = ctrl.command_deg();
            let cmd = ctrl.step(&sample);
            let target = setpoint_for(&header, cmd.action, before as f64) as f32;
            assert_eq!(
                target,
                header.yaw_target_deg(cmd.action, before),
                "{mode:?}: environment and runtime map the action differently"
            );
            last = Some((cmd, target));
        }
        let (cmd, target) = last.unwrap();
        // Constant inputs: the command has reached the target (or the range limit).
        let expect = target.clamp(header.yaw_min_deg, header.yaw_max_deg);
        if mode == ActionMode::Setpoint {
            assert_eq!(cmd.yaw_offset_deg, expect, "{mode:?}");
            assert!(
                (expect - 30.0 * cmd.action).abs() > 1e-3,
                "the asymmetric range must make the old mapping wrong"
            );
        } else {
            assert!(cmd.yaw_offset_deg >= -10.0 && cmd.yaw_offset_deg <= 30.0);
        }
    }
}

/// With a yaw dead band the environment moves each turbine's yaw as the runtime's dead band
/// and rate limit would command it, from the same targets: the yaw at the end of every
/// interval equals the reference command (the runtime's `YawDeadBand`, rate step, range
/// clamp) within the dead band's reach tolerance; and jittering actions inside the band
/// never reverse the yaw, where without the band they chatter.
#[test]
fn the_dead_band_moves_the_yaw_as_the_turbine_would() {
    use wakesteer_export::runtime::YawDeadBand;
    let (mut cfg, turb, models, sur) = parts();
    cfg.yaw_deadband_deg = 2.0;
    let mut env = FarmEnv::new(&cfg, turb.clone(), models.clone(), sur.clone()).unwrap();
    env.reset();
    let header = header_for(
        &cfg,
        Provenance {
            source: wakesteer_export::Source::Trained,
            config_hash: 0,
            seed: 0,
            train_steps: 0,
            delta_max_pct: None,
        },
    );
    assert_eq!(header.yaw_deadband_deg, 2.0);
    let max_step = header.yaw_rate_deg_s * header.control_interval_s;
    let mut reference = [0.0f32; 3];
    let mut db = [YawDeadBand::default(); 3];
    // A slow swing with jitter: the targets wander +-1 deg around a level that steps.
    let mut jitter = lcg_jitter(7);
    let mut yaws: Vec<[f64; 3]> = Vec::new();
    for k in 0..60 {
        let level = if k < 30 { 0.3f32 } else { -0.2 };
        let actions: Vec<f32> = (0..3).map(|_| level + 0.03 * jitter()).collect();
        env.step(&actions).unwrap();
        let now: Vec<f64> = env
            .agents_farm()
            .turbines()
            .iter()
            .map(|t| t.actuator.yaw_deg)
            .collect();
        for t in 0..3 {
            let target = header.yaw_target_deg(actions[t], reference[t]);
            let chase = db[t].target(target, reference[t], header.yaw_deadband_deg);
            let step = (chase - reference[t]).clamp(-max_step, max_step);
            reference[t] = (reference[t] + step).clamp(header.yaw_min_deg, header.yaw_max_deg);
            db[t].reached(reference[t], chase);
            assert!(
                (now[t] - reference[t] as f64).abs() < 1e-3,
                "step {k} turbine {t}: environment {} vs runtime {}",
                now[t],
                reference[t]
            );
        }
        yaws.push([now[0], now[1], now[2]]);
    }
    let reversals = |ys: &[[f64; 3]], t: usize| {
        let moves: Vec<f64> = ys
            .windows(2)
            .map(|w| w[1][t] - w[0][t])
            .filter(|d| d.abs() > 1e-6)
            .collect();
        moves.windows(2).filter(|m| m[0] * m[1] < 0.0).count()
    };
    // One reversal at most per turbine: the level's change at step 30.
    for t in 0..3 {
        assert!(
            reversals(&yaws, t) <= 1,
            "turbine {t}: {}",
            reversals(&yaws, t)
        );
    }
    // The same actions without a band chatter.
    cfg.yaw_deadband_deg = 0.0;
    let mut env = FarmEnv::new(&cfg, turb, models, sur).unwrap();
    env.reset();
    let mut jitter = lcg_jitter(7);
    let mut free: Vec<[f64; 3]> = Vec::new();
    for k in 0..60 {
        let level = if k < 30 { 0.3f32 } else { -0.2 };
        let actions: Vec<f32> = (0..3).map(|_| level + 0.03 * jitter()).collect();
        env.step(&actions).unwrap();
        let t = env.agents_farm().turbines();
        free.push([
            t[0].actuator.yaw_deg,
            t[1].actuator.yaw_deg,
            t[2].actuator.yaw_deg,
        ]);
    }
    assert!(
        reversals(&free, 0) >= 5,
        "no chatter without the band: {}",
        reversals(&free, 0)
    );
}

/// A small deterministic jitter in [-1, 1) (an LCG from `seed`): the same target wander in
/// every dead-band test, independent of any RNG crate.
fn lcg_jitter(seed: u32) -> impl FnMut() -> f32 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    }
}
