//! The replayed baseline farm (`baseline_replay.rs`) changes nothing an environment returns:
//! an episode on a box whose baseline was recorded by an earlier episode gives, bit for bit,
//! what simulating both farms gives, whatever the agents do, with either DEL estimator; a
//! replay that cannot go on is a typed error, never a made-up baseline.

use wakesteer_env::config::{Config, DelEstimator, DeltaMax};
use wakesteer_env::episodes::Episodes;
use wakesteer_env::{EnvError, FarmEnv, StepResult};

fn tiny(cache: &std::path::Path, estimator: DelEstimator) -> Config {
    let mut c = Config::default();
    c.env.n_env = 1;
    c.env.box_pool = 2;
    c.env.box_grid = [256, 32, 32];
    c.env.box_spacing_m = [8.0, 8.0, 8.0];
    c.env.box_cache = cache.display().to_string();
    c.env.reset_interval = 6;
    c.env.warmup_steps = 2;
    c.env.window_len = 3;
    c.env.delta_max = DeltaMax::Pct(10.0);
    c.env.del_estimator = estimator;
    c.env.surrogate = concat!(env!("CARGO_MANIFEST_DIR"), "/../sim/data/del_surrogate.bin").into();
    c
}

/// Every value of a step, as bits.
fn bits(r: &StepResult) -> Vec<u64> {
    let mut v = vec![
        r.reward.r_total.to_bits(),
        r.reward.r_power.to_bits(),
        r.reward.delta_pct.to_bits(),
        r.power_agent_kw.to_bits(),
        r.power_baseline_kw.to_bits(),
        r.truncated as u64,
    ];
    v.extend(r.obs.iter().flatten().map(|x| x.to_bits() as u64));
    for d in [
        &r.del_agent,
        &r.del_baseline,
        &r.surrogate.agent,
        &r.surrogate.baseline,
    ] {
        v.extend(d.iter().map(|x| x.to_bits()));
    }
    if let Some(p) = &r.rainflow {
        v.extend(p.agent.iter().chain(&p.baseline).map(|x| x.to_bits()));
        v.push(p.delta_pct.to_bits());
    }
    v.extend(r.yaw_travel_deg.iter().map(|x| x.to_bits()));
    v
}

/// One episode with the actions of `seed` (a different sequence per seed), every step's bits.
fn run(env: &mut FarmEnv, steps: usize, seed: u32) -> Vec<Vec<u64>> {
    let mut x = seed;
    (0..steps)
        .map(|_| {
            let a: Vec<f32> = (0..3)
                .map(|_| {
                    x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    (x >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
                })
                .collect();
            bits(&env.step(&a).unwrap())
        })
        .collect()
}

#[test]
fn a_replayed_baseline_gives_every_bit_of_a_simulated_one() {
    let root = std::env::temp_dir().join(format!("wakesteer-replay-{}", std::process::id()));
    for estimator in [DelEstimator::Surrogate, DelEstimator::Rainflow] {
        let cfg = tiny(&root.join("boxes"), estimator);
        let n = cfg.env.reset_interval;
        let mut simulating = Episodes::lazy(&cfg).unwrap();
        let mut replaying = Episodes::lazy(&cfg).unwrap().replaying_baselines();

        // The first episode on box 1 records; it is a simulation like any other.
        let mut first = replaying.episode(1).unwrap();
        assert!(!first.replays_baseline());
        let recorded = run(&mut first, n, 7);
        assert_eq!(recorded, run(&mut simulating.episode(1).unwrap(), n, 7));
        replaying.end_episode(&mut first);
        assert_eq!(replaying.recorded_baselines(), 1, "{estimator:?}");

        // Later episodes on box 1 replay it, whatever the agents do; box 0 still simulates.
        for seed in [7, 8, 9] {
            let mut again = replaying.episode(1).unwrap();
            assert!(again.replays_baseline());
            let replayed = run(&mut again, n, seed);
            assert_eq!(
                replayed,
                run(&mut simulating.episode(1).unwrap(), n, seed),
                "{estimator:?}, actions {seed}"
            );
            assert!(
                replayed.last().unwrap()[5] == 1,
                "the episode ends truncated"
            );
            // Past its record a replay is an error, not a guess.
            assert!(matches!(
                again.step(&[0.0; 3]),
                Err(EnvError::BaselineReplayEnded { recorded_steps }) if recorded_steps == n
            ));
        }
        assert!(!replaying.episode(0).unwrap().replays_baseline());

        // A reset while replaying ends the replay: the next step is an error.
        let mut reset = replaying.episode(1).unwrap();
        reset.step(&[0.1; 3]).unwrap();
        reset.reset();
        assert!(matches!(
            reset.step(&[0.0; 3]),
            Err(EnvError::BaselineReplayEnded { .. })
        ));

        // An episode cut short records nothing to replay.
        let mut short = Episodes::lazy(&cfg).unwrap().replaying_baselines();
        let mut partial = short.episode(0).unwrap();
        run(&mut partial, n - 1, 3);
        short.end_episode(&mut partial);
        assert_eq!(short.recorded_baselines(), 0);
    }
    let _ = std::fs::remove_dir_all(&root);
}
