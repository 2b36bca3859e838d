//! `trainer train`: I-SAC in N parallel environments, the paper's algorithm (one SAC learner
//! per turbine, shared reward), with a metrics CSV and the exported policy at the end.
//!
//! Each vector step: every agent acts in every environment (uniform random before
//! `learning_starts`), the environments step on worker threads, each agent stores its own
//! transitions (truncations at resets bootstrap: done = 0), then every agent does
//! `updates_per_step` SAC updates.

use crate::config::Config;
use crate::env::{farm_config, header_for, FarmEnv};
use crate::sac::{Losses, ReplayBuffer, Sac};
use indicatif::{ProgressBar, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tch::Tensor;
use wakesteer_export::runtime::OBS_DIM;
use wakesteer_export::{build_blob, ActorSpec, PolicySpec, Provenance};
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::mann::MannParams;
use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::{BoxGrid, FarmModels, TurbulenceBox};

/// The box spec of a config.
pub fn box_spec(cfg: &Config) -> BoxSpec {
    let e = &cfg.env;
    let [nx, ny, nz] = e.box_grid;
    let [dx, dy, dz] = e.box_spacing_m;
    BoxSpec {
        grid: BoxGrid {
            nx,
            ny,
            nz,
            dx,
            dy,
            dz,
        },
        mann: MannParams::default(),
        ti: e.ti,
        ws_ms: e.ws_ms,
    }
}

/// Open (or generate and cache) box `seed` of the config's pool.
pub fn pool_box(cfg: &Config, seed: u64) -> Result<Arc<TurbulenceBox>, String> {
    let (b, _) = pool::get_or_generate(Path::new(&cfg.env.box_cache), &box_spec(cfg), seed)
        .map_err(|e| e.to_string())?;
    Ok(b.shared())
}

fn write_policy(
    cfg: &Config,
    config_text: &str,
    learners: &[Sac],
    steps: usize,
    path: &Path,
) -> Result<(), String> {
    let provenance = Provenance {
        source: 1,
        config_hash: wakesteer_export::fnv1a64(config_text.as_bytes()),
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
    })
    .map_err(|e| e.to_string())?;
    std::fs::write(path, blob).map_err(|e| format!("{}: {e}", path.display()))
}

/// Train; writes `metrics.csv`, `config.toml` and `policy.bin` into `out`.
pub fn train(cfg: &Config, config_text: &str, out: &Path) -> Result<PathBuf, String> {
    train_steps(cfg, config_text, out, cfg.train.total_steps).map(|(p, _)| p)
}

/// Train for `total_steps` environment steps; also returns the wall time of the vector steps
/// after learning started (s) and how many environment steps they covered.
pub fn train_steps(
    cfg: &Config,
    config_text: &str,
    out: &Path,
    total_steps: usize,
) -> Result<(PathBuf, (f64, usize)), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    std::fs::write(out.join("config.toml"), config_text).map_err(|e| e.to_string())?;
    tch::set_num_threads(cfg.train.torch_threads.max(1));
    tch::manual_seed(cfg.train.seed as i64);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.train.seed);
    let e = &cfg.env;
    let n_agents = e.n_turbines;

    // Box pool (generated once, cached on disk) and one environment per slot.
    let pb = ProgressBar::new(e.box_pool as u64);
    pb.set_style(
        ProgressStyle::with_template("box pool {bar:30} {pos}/{len} [{elapsed}]").unwrap(),
    );
    let mut pool_boxes = Vec::new();
    for k in 0..e.box_pool as u64 {
        pool_boxes.push(pool_box(cfg, e.box_seed + k)?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    let surrogate = Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?);
    let models = Arc::new(FarmModels::new(&farm_config(e), cfg.train.seed));
    let mut envs: Vec<FarmEnv> = (0..e.n_env)
        .map(|_| {
            FarmEnv::new(
                e,
                pool_boxes[rng.gen_range(0..pool_boxes.len())].clone(),
                models.clone(),
                surrogate.clone(),
            )
        })
        .collect();
    let mut obs: Vec<Vec<[f32; OBS_DIM]>> = envs.iter_mut().map(|v| v.reset()).collect();

    let mut learners: Vec<Sac> = (0..n_agents)
        .map(|_| Sac::new(&cfg.sac, OBS_DIM as i64))
        .collect::<Result<_, _>>()?;
    let mut buffers: Vec<ReplayBuffer> = (0..n_agents)
        .map(|_| ReplayBuffer::new(cfg.sac.buffer_size, OBS_DIM))
        .collect();
    let mut metrics = std::io::BufWriter::new(
        std::fs::File::create(out.join("metrics.csv")).map_err(|e| e.to_string())?,
    );
    let del_cols: Vec<String> = (0..n_agents).map(|i| format!("del_agent_{i}")).collect();
    writeln!(
        metrics,
        "step,r_power,r_penalty,r_total,delta_pct,{},alpha,q_loss,actor_loss,env_steps_per_s",
        del_cols.join(",")
    )
    .map_err(|e| e.to_string())?;

    let vector_steps = total_steps.div_ceil(e.n_env);
    let mut learning_clock: Option<(std::time::Instant, usize)> = None;
    let pb = ProgressBar::new(vector_steps as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "training {bar:30} {pos}/{len} vector steps [{elapsed} < {eta}] {msg}",
        )
        .unwrap(),
    );
    let start = std::time::Instant::now();
    let threads = 2usize.min(e.n_env).max(1);
    let mut global_step = 0usize;
    let mut losses = vec![Losses::default(); n_agents];
    for _ in 0..vector_steps {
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
        // Step the environments on worker threads.
        let chunk = e.n_env.div_ceil(threads);
        let results: Vec<_> = std::thread::scope(|s| {
            let handles: Vec<_> = envs
                .chunks_mut(chunk)
                .zip(actions.chunks(chunk))
                .map(|(envs, acts)| {
                    s.spawn(move || {
                        envs.iter_mut()
                            .zip(acts)
                            .map(|(v, a)| v.step(a))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("env thread"))
                .collect()
        });
        // Store transitions; reset truncated environments.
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
            obs[k] = if r.truncated {
                envs[k].reset()
            } else {
                r.obs.clone()
            };
        }
        global_step += e.n_env;
        if global_step >= cfg.sac.learning_starts && learning_clock.is_none() {
            learning_clock = Some((std::time::Instant::now(), global_step));
        }
        if global_step >= cfg.sac.learning_starts && buffers[0].len() >= cfg.sac.batch_size {
            for _ in 0..cfg.train.updates_per_step {
                for (i, l) in learners.iter_mut().enumerate() {
                    let b = buffers[i].sample(cfg.sac.batch_size, &mut rng);
                    losses[i] = l.update(&b);
                }
            }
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
        .map_err(|e| e.to_string())?;
        pb.set_message(format!(
            "r_power {:+.3} | {sps:.0} env steps/s",
            mean(&|r| r.reward.r_power)
        ));
        pb.inc(1);
    }
    pb.finish_and_clear();
    metrics.flush().map_err(|e| e.to_string())?;
    let policy = out.join("policy.bin");
    write_policy(cfg, config_text, &learners, global_step, &policy)?;
    let learning = learning_clock.map_or((0.0, 0), |(t, s0)| {
        (t.elapsed().as_secs_f64(), global_step - s0)
    });
    Ok((policy, learning))
}
