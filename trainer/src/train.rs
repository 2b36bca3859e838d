//! `trainer train`: I-SAC in N parallel environments, the paper's algorithm (one SAC learner
//! per turbine, shared reward), with a metrics CSV and the exported policy at the end.
//!
//! Each vector step is the visible sequence act -> step -> store -> update -> log:
//! every agent acts in every environment (uniform random before `learning_starts`), the
//! environments step on worker threads, each agent stores its own transitions (truncations
//! at resets bootstrap: done = 0) with the reward and cost of the constraint method
//! (`objective.rs`), the Lagrange multiplier takes the measured cost (`lagrangian.rs`), then
//! every agent does `updates_per_step` SAC updates (`sac.rs`, all agents batched).
//! With `train.overlap_updates` the update runs while the environments step (on a thread
//! of their own), from the buffer and multiplier as they were before the step: act ->
//! (step | update) -> store -> log.

use crate::best_probe::ProbeTracker;
use crate::checkpoint;
use crate::config::{Config, CostPooling, PolicyExport};
use crate::env::{header_for, FarmEnv, StepResult};
use crate::error::{Error, IoAt, Result};
use crate::lagrangian::Multiplier;
use crate::objective::{self, Signal};
use crate::replay::{sample_stacked, Transition};
use crate::sac::{Agents, Losses, ReplayBuffer};
use crate::validation;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tch::Tensor;
use wakesteer_export::runtime::OBS_DIM;
use wakesteer_export::{build_blob, ActorSpec, PolicySpec, Provenance};
use wakesteer_plot::progress::bar;

pub use crate::metrics::plot_metrics;

pub use crate::episodes::{box_spec, pool_box, Episodes};

/// The blob's provenance hash of a config: FNV-1a of its TOML with the thread counts left
/// out (speed settings that do not change the result, `trainer/tests/threads.rs` and
/// `sac.rs`), so a run's blob does not depend on how many threads trained it.
pub fn config_hash(cfg: &Config) -> u64 {
    let mut c = cfg.clone();
    c.train.threads = 0;
    c.train.torch_threads = 1;
    wakesteer_export::fnv1a64(toml::to_string(&c).unwrap_or_default().as_bytes())
}

fn write_policy(cfg: &Config, agents: &Agents, steps: usize, path: &Path) -> Result<()> {
    let provenance = Provenance {
        source: wakesteer_export::Source::Trained,
        config_hash: config_hash(cfg),
        seed: cfg.train.seed,
        train_steps: steps as u64,
        delta_max_pct: cfg.env.delta_max.pct().map(|d| d as f32),
    };
    let actors = (0..agents.len())
        .map(|i| ActorSpec {
            turbine: i as u8,
            layers: agents.export_layers(i),
        })
        .collect();
    let blob = build_blob(&PolicySpec {
        header: header_for(&cfg.env, provenance),
        actors,
    })?;
    std::fs::write(path, blob).at(path)
}

/// The observation features that are the turbine's own yaw (the runtime's
/// [`wakesteer_export::runtime::YAW_FEATURES`], as tensor indices), which
/// `train.actor_observes_yaw = false` hides from the actors.
pub const YAW_FEATURES: [i64; 2] = [
    wakesteer_export::runtime::YAW_FEATURES[0] as i64,
    wakesteer_export::runtime::YAW_FEATURES[1] as i64,
];

/// Train; writes `metrics.csv`, `config.toml`, `checkpoint/` and `policy.bin` into `out`.
/// With `resume`, continues from `out/checkpoint` (the state at the last reset boundary).
pub fn train(cfg: &Config, config_text: &str, out: &Path, resume: bool) -> Result<PathBuf> {
    train_steps(cfg, config_text, out, cfg.train.total_steps, resume).map(|o| o.policy)
}

/// Wall time after learning started, by phase, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseSecs {
    /// The actors' forward passes and action draws.
    pub acting: f64,
    /// Stepping the environments (both farms, DELs, reward); with `train.overlap_updates`,
    /// only the time they took beyond the update that ran beside them.
    pub stepping: f64,
    /// Writing transitions into the replay buffers (and the multiplier's update).
    pub storing: f64,
    /// Drawing the minibatches into tensors.
    pub sampling: f64,
    /// The SAC updates.
    pub updating: f64,
    /// Metrics, progress, checkpoints, new episodes.
    pub other: f64,
}

impl PhaseSecs {
    /// The phases' sum, s.
    pub fn total(&self) -> f64 {
        self.acting + self.stepping + self.storing + self.sampling + self.updating + self.other
    }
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
    /// SAC updates (of all agents together) in that time.
    pub learning_updates: usize,
    /// The environment step a resumed run continued from.
    pub resumed_from: Option<usize>,
    /// Wall time after learning started, by phase.
    pub phase_secs: PhaseSecs,
}

/// The seed of libtorch's generator for one vector step: a function of the run seed and the
/// step only, so a resumed run draws the same noise as an uninterrupted one.
fn torch_seed(seed: u64, vector_step: usize) -> i64 {
    (seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (vector_step as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9)) as i64
        & i64::MAX
}

/// The metrics file's header: the paper's columns, and the multiplier's with the
/// Lagrangian method.
fn metrics_header(n_agents: usize, lagrangian: bool) -> String {
    let del_cols: Vec<String> = (0..n_agents).map(|i| format!("del_agent_{i}")).collect();
    let mut h = format!(
        "step,r_power,r_penalty,r_total,delta_pct,{},alpha,q_loss,actor_loss,env_steps_per_s",
        del_cols.join(",")
    );
    if lagrangian {
        h.push_str(",lambda,cost,cost_q");
    }
    h
}

/// Training state that a checkpoint holds: learners, buffers, RNG, counters, multiplier.
pub struct Learning {
    /// Every agent's learner.
    pub agents: Agents,
    /// One replay buffer per agent.
    pub buffers: Vec<ReplayBuffer>,
    /// Minibatch draws, random actions before learning starts, episode draws.
    pub rng: ChaCha8Rng,
    /// Environment steps so far (summed over the environments).
    pub global_step: usize,
    /// Vector steps so far.
    pub vector_step: usize,
    /// The Lagrange multiplier (stays 0 for the penalty method).
    pub multiplier: Multiplier,
    /// The probes' scores per episode and the best feasible one (`best_probe.rs`).
    pub probe: ProbeTracker,
}

/// Act: one action per environment and agent (`[env][agent]`), uniform random before
/// `learning_starts`, else each agent's stochastic actor (all agents in one batched pass);
/// the first `lagrangian.probe_envs` environments take the deterministic action instead.
fn act(cfg: &Config, l: &mut Learning, obs: &[Vec<[f32; OBS_DIM]>]) -> Vec<Vec<f32>> {
    let (n_env, n_agents) = (obs.len(), l.agents.len());
    let mut actions = vec![vec![0f32; n_agents]; n_env];
    if l.global_step < cfg.sac.learning_starts {
        for a in actions.iter_mut().flatten() {
            *a = l.rng.gen_range(-1.0..1.0);
        }
        return actions;
    }
    // Agent-major [N, E, obs].
    let mut flat = Vec::with_capacity(n_agents * n_env * OBS_DIM);
    for i in 0..n_agents {
        for o in obs {
            flat.extend_from_slice(&o[i]);
        }
    }
    let t = Tensor::from_slice(&flat).view([n_agents as i64, n_env as i64, OBS_DIM as i64]);
    let probes = probe_envs(cfg);
    let (acts, means) = l.agents.act_and_mean(&t);
    for (i, (per_env, mean)) in acts.chunks(n_env).zip(means.chunks(n_env)).enumerate() {
        for (k, env_a) in actions.iter_mut().enumerate() {
            env_a[i] = if k < probes { mean[k] } else { per_env[k] };
        }
    }
    actions
}

/// Environment steps before the multiplier moves (and before episodes are scored).
fn multiplier_warmup(cfg: &Config) -> usize {
    match cfg.lagrangian.warmup_steps {
        0 => cfg.sac.learning_starts,
        w => w,
    }
}

/// Whether the critics read the measured cost (only where there are cost critics).
fn critic_sees_cost(cfg: &Config) -> bool {
    objective::uses_cost(cfg) && cfg.lagrangian.critic_sees_cost
}

/// Environments acting deterministically for the multiplier (0 without the Lagrangian cost).
fn probe_envs(cfg: &Config) -> usize {
    if objective::uses_cost(cfg) {
        cfg.lagrangian.probe_envs
    } else {
        0
    }
}

/// Step every environment with its actions on `threads` threads: libgomp's team, the
/// threads the update runs on next (`on_team`), or with `on_team = false` scoped threads
/// of our own (the overlapped loop, whose update holds the team meanwhile). Either way each
/// environment steps alone, so the results are the same.
fn step_envs(
    envs: &mut [FarmEnv],
    actions: &[Vec<f32>],
    threads: usize,
    global_step: usize,
    on_team: bool,
) -> Result<Vec<StepResult>> {
    let at = |source| Error::Env {
        at: format!("environment step {global_step}"),
        source,
    };
    if on_team {
        let mut jobs: Vec<(&mut FarmEnv, &Vec<f32>)> = envs.iter_mut().zip(actions).collect();
        return crate::omp_team::map_on_team(&mut jobs, threads, &|(env, a)| env.step(a))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()
            .map_err(at);
    }
    let chunk = envs.len().div_ceil(threads.max(1));
    let results = std::thread::scope(|s| {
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
            // A worker that panicked re-raises its own panic here, message and all.
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect::<Result<Vec<Vec<_>>, _>>()
    })
    .map_err(at)?;
    Ok(results.into_iter().flatten().collect())
}

/// Store: every agent's transition of every environment, with the method's reward and
/// cost; the multiplier takes the step's pooled cost. Returns the signals.
/// `cost_before[k]`: environment k's cost at the step's start (its previous step's), which
/// becomes this step's.
fn store(
    cfg: &Config,
    l: &mut Learning,
    obs: &mut [Vec<[f32; OBS_DIM]>],
    cost_before: &mut [f32],
    actions: &[Vec<f32>],
    results: &[StepResult],
) -> Vec<Signal> {
    let signals: Vec<Signal> = results.iter().map(|r| objective::signal(cfg, r)).collect();
    for (k, (r, sig)) in results.iter().zip(&signals).enumerate() {
        for (i, buf) in l.buffers.iter_mut().enumerate() {
            buf.push(Transition {
                obs: &obs[k][i],
                action: actions[k][i],
                reward: sig.rewards[i],
                cost_before: cost_before[k],
                cost: sig.cost,
                next_obs: &r.obs[i],
                done: false,
            });
        }
        obs[k] = r.obs.clone();
        cost_before[k] = sig.cost;
    }
    let ri = cfg.env.reset_interval.max(1);
    if l.vector_step % ri >= ri / 2 {
        for (r, sig) in results.iter().zip(&signals).take(probe_envs(cfg)) {
            l.probe.observe(r.reward.r_power, sig.cost as f64);
        }
    }
    l.global_step += results.len();
    l.vector_step += 1;
    if objective::uses_cost(cfg) {
        // The deterministic probes' cost when there are any (the exported policy's), else the
        // pool's.
        let measured = match probe_envs(cfg) {
            0 => &signals[..],
            p => &signals[..p.min(signals.len())],
        };
        let pooled = match cfg.lagrangian.cost_pooling {
            CostPooling::Mean => {
                measured.iter().map(|s| s.cost as f64).sum::<f64>() / measured.len() as f64
            }
            CostPooling::Max => measured
                .iter()
                .map(|s| s.cost as f64)
                .fold(f64::NEG_INFINITY, f64::max),
        };
        let warmup = multiplier_warmup(cfg);
        l.multiplier
            .observe(&cfg.lagrangian, pooled, l.global_step >= warmup);
    }
    signals
}

/// Update: `updates_per_step` SAC updates of every agent, each with freshly sampled
/// minibatches (drawn in agent order); returns the last update's losses and the time spent
/// (sampling, updating), s.
fn update(cfg: &Config, l: &mut Learning, losses: &mut Losses) -> (f64, f64) {
    let (mut sampling, mut updating) = (0.0, 0.0);
    if l.global_step < cfg.sac.learning_starts || l.buffers[0].len() < cfg.sac.batch_size {
        return (0.0, 0.0);
    }
    let with_costs = l.agents.has_cost_critics();
    for _ in 0..cfg.train.updates_per_step {
        let t = Instant::now();
        let batch = sample_stacked(
            &l.buffers,
            cfg.sac.batch_size,
            with_costs,
            critic_sees_cost(cfg),
            &mut l.rng,
        );
        sampling += t.elapsed().as_secs_f64();
        let t = Instant::now();
        *losses = l.agents.update(&batch, l.multiplier.lambda);
        updating += t.elapsed().as_secs_f64();
    }
    (sampling, updating)
}

/// Log: one metrics row (means over the environments).
fn log_row(
    metrics: &mut impl Write,
    cfg: &Config,
    l: &Learning,
    results: &[StepResult],
    losses: &Losses,
    steps_per_s: f64,
) -> std::io::Result<()> {
    let n = results.len() as f64;
    let mean = |f: &dyn Fn(&StepResult) -> f64| results.iter().map(f).sum::<f64>() / n;
    let dels: Vec<String> = (0..l.agents.len())
        .map(|i| format!("{:.2}", mean(&|r| r.del_agent[i])))
        .collect();
    write!(
        metrics,
        "{},{:.6},{:.6},{:.6},{:.4},{},{:.5},{:.6},{:.6},{:.1}",
        l.global_step,
        mean(&|r| r.reward.r_power),
        mean(&|r| r.reward.r_penalty),
        mean(&|r| r.reward.r_total),
        mean(&|r| r.reward.delta_pct),
        dels.join(","),
        losses.alpha,
        losses.q_loss,
        losses.actor_loss,
        steps_per_s
    )?;
    if objective::uses_cost(cfg) {
        write!(
            metrics,
            ",{:.6},{:.6},{:.6}",
            l.multiplier.lambda,
            l.multiplier.cost(),
            losses.cost_q
        )?;
    }
    writeln!(metrics)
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
    let e = &cfg.env;
    let n_agents = e.n_turbines;

    // Box pool (generated once, cached on disk) and one environment per slot. Every episode
    // starts from the developed flow of a box drawn from the pool (`Episodes`), so the state
    // at an episode boundary is the learners, the buffers, the multiplier and the RNG: that
    // is a checkpoint.
    let pb = bar(e.box_pool as u64, "box pool");
    // The greedy baseline farm of a box is recorded by its first episode and replayed by
    // the later ones (`baseline_replay.rs`: the same bits, less stepping).
    let mut episodes = Episodes::new(cfg, || pb.inc(1))?.replaying_baselines();
    pb.finish_and_clear();
    type Slots = (Vec<FarmEnv>, Vec<Vec<[f32; OBS_DIM]>>);
    let mut rebuild = |rng: &mut ChaCha8Rng, finished: &mut [FarmEnv]| -> Result<Slots> {
        for env in finished.iter_mut() {
            episodes.end_episode(env);
        }
        let mut envs: Vec<FarmEnv> = (0..e.n_env)
            .map(|_| episodes.draw(rng))
            .collect::<wakesteer_env::Result<_>>()?;
        let obs = envs.iter_mut().map(|v| v.observation()).collect();
        Ok((envs, obs))
    };

    // With `critic_sees_cost` the critics read the measured cost after the observation.
    let critic_obs_dim = OBS_DIM + usize::from(critic_sees_cost(cfg));
    let mut agents = Agents::with_critic_inputs(
        &cfg.sac,
        n_agents,
        OBS_DIM as i64,
        critic_obs_dim as i64,
        objective::uses_cost(cfg),
    )?;
    if cfg.lagrangian.cost_gamma > 0.0 {
        agents.set_cost_gamma(cfg.lagrangian.cost_gamma);
    }
    let ckpt = out.join("checkpoint");
    if !cfg.train.actor_observes_yaw {
        agents.ignore_actor_inputs(&YAW_FEATURES)?;
    }
    let resuming = resume && ckpt.join("state.toml").exists();
    let snapshots = out.join("candidates");
    if !resuming && snapshots.exists() {
        // A fresh run's candidates are its own (a resumed run rewrites the same ones).
        std::fs::remove_dir_all(&snapshots).at(&snapshots)?;
    }
    // A resumed run's actors come from its checkpoint: no search again.
    if !resuming {
        if let Some(actions) = crate::warm_start::actions(cfg, out)? {
            agents.warm_start(&actions)?;
        }
    }
    let mut l = Learning {
        agents,
        buffers: (0..n_agents)
            .map(|_| ReplayBuffer::new(cfg.sac.buffer_size, OBS_DIM))
            .collect(),
        rng: ChaCha8Rng::seed_from_u64(cfg.train.seed),
        global_step: 0,
        vector_step: 0,
        multiplier: Multiplier::new(&cfg.lagrangian),
        probe: ProbeTracker::default(),
    };
    let mut resumed_from = None;
    let metrics_path = out.join("metrics.csv");
    let header = metrics_header(n_agents, objective::uses_cost(cfg));
    if resuming {
        checkpoint::load(&ckpt, &mut l)?;
        // Keep the metrics up to the checkpoint; the rest is recomputed.
        let old = std::fs::read_to_string(&metrics_path).unwrap_or_default();
        let mut text = format!("{header}\n");
        for line in old.lines().skip(1) {
            if line
                .split(',')
                .next()
                .and_then(|s| s.parse::<usize>().ok())
                .is_some_and(|s| s <= l.global_step)
            {
                text.push_str(line);
                text.push('\n');
            }
        }
        std::fs::write(&metrics_path, text).at(&metrics_path)?;
        eprintln!(
            "resuming {} from environment step {}",
            out.display(),
            l.global_step
        );
        resumed_from = Some(l.global_step);
    } else {
        std::fs::write(&metrics_path, format!("{header}\n")).at(&metrics_path)?;
    }
    let mut metrics = std::io::BufWriter::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&metrics_path)
            .at(&metrics_path)?,
    );
    let (mut envs, mut obs) = rebuild(&mut l.rng, &mut [])?;
    // Each environment's measured cost at the step's start: 0 at an episode's start (the
    // developed flow has no yaw in its DEL window yet).
    let mut cost_before = vec![0f32; obs.len()];

    let vector_steps = total_steps.div_ceil(e.n_env);
    let mut learning_clock: Option<(Instant, usize, usize)> = None;
    let mut learning_updates = 0usize;
    let pb = bar(vector_steps as u64, "training (vector steps)");
    let start = Instant::now();
    let threads = cfg.train.threads.clamp(1, e.n_env.max(1));
    let mut losses = Losses::default();
    pb.set_position(l.vector_step as u64);
    let mut phase = PhaseSecs::default();
    while l.vector_step < vector_steps {
        let learning = learning_clock.is_some();
        let t = Instant::now();
        tch::manual_seed(torch_seed(cfg.train.seed, l.vector_step));
        let actions = act(cfg, &mut l, &obs);
        let acting = t.elapsed().as_secs_f64();

        let t = Instant::now();
        let (results, overlapped) = if cfg.train.overlap_updates {
            // The environments step on a thread of their own while the agents update from
            // the buffer as it was before this step (`train.overlap_updates`).
            let at = l.global_step;
            let (stepped, su) = std::thread::scope(|s| {
                let h = s.spawn(|| step_envs(&mut envs, &actions, threads, at, false));
                let su = update(cfg, &mut l, &mut losses);
                let stepped = h.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
                (stepped, su)
            });
            (stepped?, Some(su))
        } else {
            (
                step_envs(&mut envs, &actions, threads, l.global_step, true)?,
                None,
            )
        };
        // Overlapped: only the time the environments took beyond the update counts here.
        let stepping =
            (t.elapsed().as_secs_f64() - overlapped.map_or(0.0, |(s, u)| s + u)).max(0.0);

        let t = Instant::now();
        let before = l.global_step;
        store(cfg, &mut l, &mut obs, &mut cost_before, &actions, &results);
        let storing = t.elapsed().as_secs_f64();
        if validation::snapshot_due(cfg, before, l.global_step) {
            let p = validation::snapshot_path(out, l.global_step);
            if let Some(dir) = p.parent() {
                std::fs::create_dir_all(dir).at(dir)?;
            }
            write_policy(cfg, &l.agents, l.global_step, &p)?;
        }
        if l.global_step >= cfg.sac.learning_starts && learning_clock.is_none() {
            learning_clock = Some((Instant::now(), l.global_step, l.vector_step));
        }

        let (sampling, updating) = overlapped.unwrap_or_else(|| update(cfg, &mut l, &mut losses));

        let t = Instant::now();
        let sps = l.global_step as f64 / start.elapsed().as_secs_f64();
        log_row(&mut metrics, cfg, &l, &results, &losses, sps).at(&metrics_path)?;
        let n = results.len() as f64;
        pb.set_message(format!(
            "r_power {:+.3} | {sps:.0} env steps/s",
            results.iter().map(|r| r.reward.r_power).sum::<f64>() / n
        ));
        pb.inc(1);
        // All environments reach the reset interval together: checkpoint, then new episodes.
        if results[0].truncated {
            let active = l.global_step >= multiplier_warmup(cfg);
            if probe_envs(cfg) > 0
                && l.probe
                    .end_episode(cfg.lagrangian.export_cost_max, active, l.global_step)
            {
                write_policy(cfg, &l.agents, l.global_step, &out.join("best_policy.bin"))?;
            }
            let episode = l.vector_step / e.reset_interval.max(1);
            if episode.is_multiple_of(cfg.train.checkpoint_every_episodes.max(1)) {
                metrics.flush().at(&metrics_path)?;
                checkpoint::save(&ckpt, &l)?;
            }
            (envs, obs) = rebuild(&mut l.rng, &mut envs)?;
            cost_before.fill(0.0);
        }
        if learning {
            phase.acting += acting;
            phase.stepping += stepping;
            phase.storing += storing;
            phase.sampling += sampling;
            phase.updating += updating;
            phase.other += t.elapsed().as_secs_f64();
            if updating > 0.0 {
                learning_updates += cfg.train.updates_per_step;
            }
        }
    }
    pb.finish_and_clear();
    metrics.flush().at(&metrics_path)?;
    let policy = out.join("policy.bin");
    let best = out.join("best_policy.bin");
    if cfg.validation.enabled() {
        // The snapshot that does best on the validation boxes is the run's (`validation.rs`).
        let last = out.join("last_policy.bin");
        write_policy(cfg, &l.agents, l.global_step, &last)?;
        let best = l.probe.best.is_some().then_some(best.as_path());
        let (cands, chosen) =
            validation::validate(cfg, out, validation::candidates(out, &last, best)?)?;
        let c = &cands[chosen];
        eprintln!(
            "validation: exporting {} ({:+.2} % mean gain, {:.0} % within on the worst of {} boxes)",
            c.name,
            100.0 * c.mean_gain(),
            100.0 * c.min_within(),
            c.scores.len()
        );
        std::fs::copy(&c.path, &policy).at(&policy)?;
    } else if cfg.lagrangian.export == PolicyExport::BestProbe
        && l.probe.best.is_some()
        && best.exists()
    {
        // The best feasible episode's policy is the run's; the last snapshot is kept beside.
        write_policy(cfg, &l.agents, l.global_step, &out.join("last_policy.bin"))?;
        std::fs::copy(&best, &policy).at(&policy)?;
    } else {
        write_policy(cfg, &l.agents, l.global_step, &policy)?;
    }
    // Training curves; a missing font only costs the picture, never the run.
    if let Err(e) = plot_metrics(&metrics_path, &out.join("training.png")) {
        eprintln!("warning: no training.png: {e}");
    }
    let (learning_secs, learning_steps) = learning_clock.map_or((0.0, 0), |(t, s0, _)| {
        (t.elapsed().as_secs_f64(), l.global_step - s0)
    });
    Ok(TrainOutcome {
        policy,
        learning_secs,
        learning_steps,
        learning_updates,
        resumed_from,
        phase_secs: phase,
    })
}
