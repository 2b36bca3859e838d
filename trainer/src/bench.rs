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
    let (a, st, u) = o.phase_secs;
    let t = o.learning_secs.max(1e-9);
    Ok((o.learning_steps as f64 / t, [a / t, st / t, u / t]))
}
