//! `trainer train`: I-SAC in N parallel environments, the paper's algorithm (one SAC learner
//! per turbine, shared reward), with a metrics CSV and the exported policy at the end.
//!
//! Each vector step: every agent acts in every environment (uniform random before
//! `learning_starts`), the environments step on worker threads, each agent stores its own
//! transitions (truncations at resets bootstrap: done = 0), then every agent does
//! `updates_per_step` SAC updates.

use crate::checkpoint;
use crate::config::Config;
use crate::env::{header_for, FarmEnv};
use crate::error::{Error, IoAt, Result};
use crate::sac::{Batch, Losses, ReplayBuffer, Sac, UpdateNoise};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::{Path, PathBuf};
use tch::Tensor;
use wakesteer_export::runtime::OBS_DIM;
use wakesteer_export::{build_blob, ActorSpec, PolicySpec, Provenance};
use wakesteer_sim::progress::bar;

pub use crate::metrics::plot_metrics;

pub use crate::episodes::{box_spec, pool_box, Episodes};

/// The blob's provenance hash of a config: FNV-1a of its TOML with the worker-thread count
/// left out (a speed setting that does not change the result), so a run's blob does not
/// depend on how many threads trained it.
pub fn config_hash(cfg: &Config) -> u64 {
    let mut c = cfg.clone();
    c.train.threads = 0;
    wakesteer_export::fnv1a64(toml::to_string(&c).unwrap_or_default().as_bytes())
}

fn write_policy(cfg: &Config, learners: &[Sac], steps: usize, path: &Path) -> Result<()> {
    let provenance = Provenance {
        source: wakesteer_export::Source::Trained,
        config_hash: config_hash(cfg),
        seed: cfg.train.seed,
        train_steps: steps as u64,
        delta_max_pct: cfg.env.delta_max.pct().map(|d| d as f32),
    };
    let actors = learners
        .iter()
        .enumerate()
        .map(|(i, s)| ActorSpec {
            turbine: i as u8,
            layers: s.export_layers(),
        })
        .collect();
    let blob = build_blob(&PolicySpec {
        header: header_for(&cfg.env, provenance),
        actors,
    })?;
    std::fs::write(path, blob).at(path)
}

/// One update of every learner with its own minibatch and noise, `threads` learners at a
/// time on scoped threads (libtorch ops on disjoint tensors; the global generator is not
/// touched, so any thread count gives the same bits).
fn update_learners(
    learners: &mut [Sac],
    work: Vec<(Batch, UpdateNoise)>,
    losses: &mut [Losses],
    threads: usize,
) {
    if threads <= 1 {
        for ((l, (b, noise)), out) in learners.iter_mut().zip(work).zip(losses.iter_mut()) {
            *out = l.update_with_noise(&b, noise);
        }
        return;
    }
    let per = learners.len().div_ceil(threads);
    let mut work = work;
    std::thread::scope(|s| {
        let mut rest = &mut learners[..];
        let mut outs = &mut losses[..];
        let mut handles = Vec::new();
        while !rest.is_empty() {
            let k = per.min(rest.len());
            let (mine, tail) = rest.split_at_mut(k);
            let (my_out, out_tail) = outs.split_at_mut(k);
            let my_work: Vec<(Batch, UpdateNoise)> = work.drain(..k).collect();
            rest = tail;
            outs = out_tail;
            handles.push(s.spawn(move || {
                for ((l, (b, noise)), out) in mine.iter_mut().zip(my_work).zip(my_out.iter_mut()) {
                    *out = l.update_with_noise(&b, noise);
                }
            }));
        }
        for h in handles {
            h.join().expect("update thread");
        }
    });
}

/// Train; writes `metrics.csv`, `config.toml`, `checkpoint/` and `policy.bin` into `out`.
/// With `resume`, continues from `out/checkpoint` (the state at the last reset boundary).
pub fn train(cfg: &Config, config_text: &str, out: &Path, resume: bool) -> Result<PathBuf> {
    train_steps(cfg, config_text, out, cfg.train.total_steps, resume).map(|o| o.policy)
}

/// What a training call did.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    /// The exported policy.
    pub policy: PathBuf,
    /// Wall time of the vector steps after learning started, s.
    pub learning_secs: f64,
    /// Environment steps in that time.
    pub learning_steps: usize,
    /// The environment step a resumed run continued from.
    pub resumed_from: Option<usize>,
    /// Wall time after learning started, by phase, s: (acting, stepping the environments,
    /// updating the learners).
    pub phase_secs: (f64, f64, f64),
}

/// The seed of libtorch's generator for one vector step: a function of the run seed and the
/// step only, so a resumed run draws the same noise as an uninterrupted one.
fn torch_seed(seed: u64, vector_step: usize) -> i64 {
    (seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (vector_step as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9)) as i64
        & i64::MAX
}

/// Train for `total_steps` environment steps; also returns the wall time of the vector steps
/// after learning started (s) and how many environment steps they covered.
pub fn train_steps(
    cfg: &Config,
    config_text: &str,
    out: &Path,
    total_steps: usize,
    resume: bool,
) -> Result<TrainOutcome> {
    std::fs::create_dir_all(out).at(out)?;
    std::fs::write(out.join("config.toml"), config_text).at(&out.join("config.toml"))?;
    tch::set_num_threads(cfg.train.torch_threads.max(1));
    tch::manual_seed(cfg.train.seed as i64);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.train.seed);
    let e = &cfg.env;
    let n_agents = e.n_turbines;

    // Box pool (generated once, cached on disk) and one environment per slot. Every episode
    // starts from the developed flow of a box drawn from the pool (`Episodes`), so the state
    // at an episode boundary is the learners, the buffers and the RNG: that is a checkpoint.
    let pb = bar(e.box_pool as u64, "box pool");
    let mut episodes = Episodes::new(cfg, || pb.inc(1))?;
    pb.finish_and_clear();
    let mut rebuild = |rng: &mut ChaCha8Rng| -> Result<(Vec<FarmEnv>, Vec<Vec<[f32; OBS_DIM]>>)> {
        let mut envs: Vec<FarmEnv> = (0..e.n_env)
            .map(|_| episodes.draw(rng))
            .collect::<Result<_>>()?;
        let obs = envs.iter_mut().map(|v| v.observation()).collect();
        Ok((envs, obs))
    };

    let mut learners: Vec<Sac> = (0..n_agents)
        .map(|_| Sac::new(&cfg.sac, OBS_DIM as i64))
        .collect::<Result<_, _>>()?;
    let mut buffers: Vec<ReplayBuffer> = (0..n_agents)
        .map(|_| ReplayBuffer::new(cfg.sac.buffer_size, OBS_DIM))
        .collect();
    let ckpt = out.join("checkpoint");
    let (mut global_step, mut vector_step) = (0usize, 0usize);
    let mut resumed_from = None;
    let metrics_path = out.join("metrics.csv");
    let del_cols: Vec<String> = (0..n_agents).map(|i| format!("del_agent_{i}")).collect();
    let header = format!(
        "step,r_power,r_penalty,r_total,delta_pct,{},alpha,q_loss,actor_loss,env_steps_per_s",
        del_cols.join(",")
    );
    if resume && ckpt.join("state.toml").exists() {
        let (r, g, v) = checkpoint::load(&ckpt, &mut learners, &mut buffers)?;
        rng = r;
        global_step = g;
        vector_step = v;
        // Keep the metrics up to the checkpoint; the rest is recomputed.
        let old = std::fs::read_to_string(&metrics_path).unwrap_or_default();
        let mut text = format!("{header}\n");
        for l in old.lines().skip(1) {
            if l.split(',')
                .next()
                .and_then(|s| s.parse::<usize>().ok())
                .is_some_and(|s| s <= global_step)
            {
                text.push_str(l);
                text.push('\n');
            }
        }
        std::fs::write(&metrics_path, text).at(&metrics_path)?;
        eprintln!(
            "resuming {} from environment step {global_step}",
            out.display()
        );
        resumed_from = Some(global_step);
    } else {
        std::fs::write(&metrics_path, format!("{header}\n")).at(&metrics_path)?;
    }
    let mut metrics = std::io::BufWriter::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&metrics_path)
            .at(&metrics_path)?,
    );
    let (mut envs, mut obs) = rebuild(&mut rng)?;

    let vector_steps = total_steps.div_ceil(e.n_env);
    let mut learning_clock: Option<(std::time::Instant, usize)> = None;
    let pb = bar(vector_steps as u64, "training (vector steps)");
    let start = std::time::Instant::now();
    let threads = cfg.train.threads.clamp(1, e.n_env.max(1));
    let update_threads = cfg.train.threads.clamp(1, n_agents.max(1));
    let mut losses = vec![Losses::default(); n_agents];
    pb.set_position(vector_step as u64);
    let mut phase_secs = (0.0f64, 0.0f64, 0.0f64);
    while vector_step < vector_steps {
        let t_acting = std::time::Instant::now();
        tch::manual_seed(torch_seed(cfg.train.seed, vector_step));
        // Actions per environment and agent.
        let mut actions = vec![vec![0f32; n_agents]; e.n_env];
        if global_step < cfg.sac.learning_starts {
            for a in actions.iter_mut().flatten() {
                *a = rng.gen_range(-1.0..1.0);
            }
        } else {
            for (i, l) in learners.iter().enumerate() {
                let flat: Vec<f32> = obs.iter().flat_map(|o| o[i]).collect();
                let acts = l.act(&Tensor::from_slice(&flat).view([e.n_env as i64, OBS_DIM as i64]));
                for (env_a, a) in actions.iter_mut().zip(acts) {
                    env_a[i] = a;
                }
            }
        }
        let acting_secs = t_acting.elapsed().as_secs_f64();
        let t_stepping = std::time::Instant::now();
        // Step the environments on worker threads.
        let chunk = e.n_env.div_ceil(threads);
        let results: Vec<crate::env::StepResult> = std::thread::scope(|s| {
            let handles: Vec<_> = envs
                .chunks_mut(chunk)
                .zip(actions.chunks(chunk))
                .map(|(envs, acts)| {
                    s.spawn(move || {
                        envs.iter_mut()
                            .zip(acts)
                            .map(|(v, a)| v.step(a))
                            .collect::<Result<Vec<_>, _>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("env thread"))
                .collect::<Result<Vec<Vec<_>>, _>>()
        })
        .map_err(|source| Error::Env {
            at: format!("environment step {global_step}"),
            source,
        })?
        .into_iter()
        .flatten()
        .collect();
        let stepping_secs = t_stepping.elapsed().as_secs_f64();
        // Store transitions (a truncation bootstraps: done = 0).
        for (k, r) in results.iter().enumerate() {
            for i in 0..n_agents {
                buffers[i].push(
                    &obs[k][i],
                    actions[k][i],
                    r.reward.r_total as f32,
                    &r.obs[i],
                    false,
                );
            }
            obs[k] = r.obs.clone();
        }
        global_step += e.n_env;
        vector_step += 1;
        if global_step >= cfg.sac.learning_starts && learning_clock.is_none() {
            learning_clock = Some((std::time::Instant::now(), global_step));
        }
        let t_update = std::time::Instant::now();
        if global_step >= cfg.sac.learning_starts && buffers[0].len() >= cfg.sac.batch_size {
            for _ in 0..cfg.train.updates_per_step {
                // Minibatches and noise drawn here in agent order, updates on threads.
                let work: Vec<(Batch, UpdateNoise)> = learners
                    .iter()
                    .zip(&buffers)
                    .map(|(l, buf)| {
                        let b = buf.sample(cfg.sac.batch_size, &mut rng);
                        let noise = l.draw_update_noise(cfg.sac.batch_size as i64);
                        (b, noise)
                    })
                    .collect();
                update_learners(&mut learners, work, &mut losses, update_threads);
            }
        }
        if learning_clock.is_some() {
            phase_secs.0 += acting_secs;
            phase_secs.1 += stepping_secs;
            phase_secs.2 += t_update.elapsed().as_secs_f64();
        }
        let n = results.len() as f64;
        let mean =
            |f: &dyn Fn(&crate::env::StepResult) -> f64| results.iter().map(f).sum::<f64>() / n;
        let dels: Vec<String> = (0..n_agents)
            .map(|i| format!("{:.2}", mean(&|r| r.del_agent[i])))
            .collect();
        let sps = global_step as f64 / start.elapsed().as_secs_f64();
        let r_total = mean(&|r| r.reward.r_total);
        writeln!(
            metrics,
            "{global_step},{:.6},{:.6},{:.6},{:.4},{},{:.5},{:.6},{:.6},{:.1}",
            mean(&|r| r.reward.r_power),
            mean(&|r| r.reward.r_penalty),
            r_total,
            mean(&|r| r.reward.delta_pct),
            dels.join(","),
            losses[0].alpha,
            losses.iter().map(|l| l.q_loss).sum::<f64>() / n_agents as f64,
            losses.iter().map(|l| l.actor_loss).sum::<f64>() / n_agents as f64,
            sps
        )
        .at(&metrics_path)?;
        pb.set_message(format!(
            "r_power {:+.3} | {sps:.0} env steps/s",
            mean(&|r| r.reward.r_power)
        ));
        pb.inc(1);
        // All environments reach the reset interval together: checkpoint, then new episodes.
        if results[0].truncated {
            let episode = vector_step / e.reset_interval.max(1);
            if episode % cfg.train.checkpoint_every_episodes.max(1) == 0 {
                metrics.flush().at(&metrics_path)?;
                checkpoint::save(&ckpt, &learners, &buffers, &rng, global_step, vector_step)?;
            }
            (envs, obs) = rebuild(&mut rng)?;
        }
    }
    pb.finish_and_clear();
    metrics.flush().at(&metrics_path)?;
    let policy = out.join("policy.bin");
    write_policy(cfg, &learners, global_step, &policy)?;
    // Training curves; a missing font only costs the picture, never the run.
    if let Err(e) = plot_metrics(&metrics_path, &out.join("training.png")) {
        eprintln!("warning: no training.png: {e}");
    }
    let (learning_secs, learning_steps) = learning_clock.map_or((0.0, 0), |(t, s0)| {
        (t.elapsed().as_secs_f64(), global_step - s0)
    });
    Ok(TrainOutcome {
        policy,
        learning_secs,
        learning_steps,
        resumed_from,
        phase_secs,
    })
}
