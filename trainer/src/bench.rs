//! `trainer bench`: training throughput (with SAC updates) and the environment's cost per
//! step for each DEL estimator, measured in one run so the ratios compare like with like.

use crate::config::{Config, DelEstimator};
use crate::env::{farm_config, FarmEnv};
use crate::error::{Error, Result};
use crate::train;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::sync::Arc;
use wakesteer_sim::bench::thread_cpu_s;
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::FarmModels;

/// CPU cost on the calling thread, s: the developed-flow spin-up of one box (with the
/// observation warm-up), and one environment step (both farms over one control interval,
/// DELs, reward) after it, with random setpoints.
pub fn env_step_cpu_s(cfg: &Config, estimator: DelEstimator, steps: usize) -> Result<(f64, f64)> {
    let mut e = cfg.env.clone();
    e.del_estimator = estimator;
    let turb = train::pool_box(cfg, e.box_seed)?;
    let models = Arc::new(FarmModels::new(&farm_config(&e), 1));
    let sur = Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?);
    let t_spin = thread_cpu_s();
    let mut env = FarmEnv::developed(&e, turb, models, sur, estimator == DelEstimator::Rainflow);
    env.reset();
    let spin = thread_cpu_s() - t_spin;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let t0 = thread_cpu_s();
    for _ in 0..steps {
        let a: Vec<f32> = (0..e.n_turbines)
            .map(|_| rng.gen_range(-1.0..1.0))
            .collect();
        env.step(&a).map_err(|source| Error::Env {
            at: "bench step".into(),
            source,
        })?;
    }
    Ok((spin, (thread_cpu_s() - t0) / steps.max(1) as f64))
}

/// Training throughput with updates: environment steps per second of wall time, and the
/// share of the wall time in (acting, stepping, updating).
pub fn training_steps_per_s(cfg: &Config, steps: usize) -> Result<(f64, [f64; 3])> {
    let mut cfg = cfg.clone();
    // Learning starts after one batch's worth of steps, so the timed part has updates; two
    // boxes stand in for the pool (throughput does not depend on which box).
    cfg.sac.learning_starts = cfg.sac.batch_size.max(cfg.env.n_env);
    cfg.env.box_pool = cfg.env.box_pool.min(2);
    let out = std::env::temp_dir().join(format!(
        "wakesteer-bench-{}-{:?}-{}",
        std::process::id(),
        cfg.env.del_estimator,
        cfg.train.threads
    ));
    let o = train::train_steps(&cfg, "bench", &out, cfg.sac.learning_starts + steps, false);
    let _ = std::fs::remove_dir_all(&out);
    let o = o?;
    let p = o.phase_secs;
    let t = o.learning_secs.max(1e-9);
    Ok((
        o.learning_steps as f64 / t,
        [p.acting / t, p.stepping / t, p.updating / t],
    ))
}

/// Wall time of one SAC update of every agent together (s, median of `repeats` timings of
/// `updates` updates each, after a warm-up), on random minibatches of the config's shapes,
/// with `torch_threads` intra-op threads; `cost_critics` as the Lagrangian method has them.
pub fn update_secs(
    cfg: &Config,
    cost_critics: bool,
    torch_threads: i32,
    updates: usize,
    repeats: usize,
) -> Result<f64> {
    use crate::sac::Agents;
    use tch::{Kind, Tensor};
    tch::set_num_threads(torch_threads.max(1));
    tch::manual_seed(1);
    let n = cfg.env.n_turbines as i64;
    let b = cfg.sac.batch_size as i64;
    let d = wakesteer_export::runtime::OBS_DIM as i64;
    let mut agents = Agents::new(&cfg.sac, n as usize, d, cost_critics)?;
    let opts = (Kind::Float, tch::Device::Cpu);
    let batch = crate::replay::Batch {
        obs: Tensor::rand([n, b, d], opts),
        actions: Tensor::rand([n, b, 1], opts) * 2.0 - 1.0,
        rewards: Tensor::rand([n, b, 1], opts) * 0.1,
        costs: cost_critics.then(|| Tensor::rand([n, b, 1], opts)),
        next_obs: Tensor::rand([n, b, d], opts),
        dones: Tensor::zeros([n, b, 1], opts),
    };
    for _ in 0..updates.min(20) {
        agents.update(&batch, 0.5);
    }
    let mut times: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let t = std::time::Instant::now();
            for _ in 0..updates {
                agents.update(&batch, 0.5);
            }
            t.elapsed().as_secs_f64() / updates as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}
