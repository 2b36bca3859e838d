//! `trainer bench`: where a training run's time goes, measured in one run so that every
//! ratio compares like with like: training throughput with updates and its split by phase
//! (acting, stepping, storing, sampling, updating), the agents' update against the FLOPs it
//! must do and the GEMM rate of this machine now (`gemm_rate.rs`), a CleanRL-style PyTorch
//! update of the same networks (child process), MKL's native kernels against the portable
//! ones (child process: MKL reads `MKL_CBWR` once per process), and the environment's cost
//! per step for each DEL estimator. [`run`] returns a [`BenchReport`] that prints itself.

use crate::config::{Config, DelEstimator};
use crate::env::{farm_config, FarmEnv};
use crate::error::{Error, Result};
use crate::gemm_rate::{
    gemm_gflops, pytorch_baseline, rust_gemm_gflops, rust_grouped_gemm_gflops, sac_update_flops,
    PytorchTiming,
};
use crate::train::{self, PhaseSecs};
use rand::{Rng, SeedableRng};
use std::fmt;
use std::path::{Path, PathBuf};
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
    let models = Arc::new(FarmModels::new(&farm_config(&e)?, 1));
    let sur = Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?);
    let t_spin = thread_cpu_s();
    let mut env = FarmEnv::developed(&e, turb, models, sur, estimator == DelEstimator::Rainflow)?;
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

/// The replayed greedy baseline farm (`wakesteer_env::baseline_replay`) against simulating it.
#[derive(Clone, Copy, Debug)]
pub struct ReplayCost {
    /// CPU per environment step simulating both farms, s (the recording episode's first
    /// steps).
    pub simulated_step_s: f64,
    /// CPU per environment step replaying the baseline, s (the same steps of the next
    /// episode on the same box).
    pub replayed_step_s: f64,
    /// Expected share of a full run's environment steps in episodes that replay
    /// ([`replayed_share`]).
    pub replayed_share: f64,
}

/// CPU per step simulating and replaying the baseline farm: one whole episode on the
/// config's first pool box records it, then the next episode on that box replays it; the
/// first `steps` steps of each are timed, with the same random actions.
pub fn replay_cost(cfg: &Config, steps: usize) -> Result<ReplayCost> {
    let mut episodes = train::Episodes::lazy(cfg)?.replaying_baselines();
    let n = cfg.env.reset_interval.max(1);
    let steps = steps.clamp(1, n);
    let time_episode = |env: &mut FarmEnv| -> Result<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut timed = 0.0;
        for k in 0..n {
            let a: Vec<f32> = (0..cfg.env.n_turbines)
                .map(|_| rng.gen_range(-1.0..1.0))
                .collect();
            let t0 = thread_cpu_s();
            env.step(&a).map_err(|source| Error::Env {
                at: "bench replay step".into(),
                source,
            })?;
            if k < steps {
                timed += thread_cpu_s() - t0;
            }
        }
        Ok(timed / steps as f64)
    };
    let mut first = episodes.episode(0)?;
    let simulated_step_s = time_episode(&mut first)?;
    episodes.end_episode(&mut first);
    let mut again = episodes.episode(0)?;
    if !again.replays_baseline() {
        return Err(Error::Config(
            "bench: the second episode on a box did not replay its baseline farm".into(),
        ));
    }
    let replayed_step_s = time_episode(&mut again)?;
    Ok(ReplayCost {
        simulated_step_s,
        replayed_step_s,
        replayed_share: replayed_share(cfg),
    })
}

/// Expected share of a full run's environment steps that replay the baseline farm: every
/// reset interval all `n_env` environments draw a box uniformly from the pool of `P`, and an
/// episode replays when an earlier round already finished one on its box, so round `r`
/// replays with probability `1 - (1 - 1/P)^(n_env r)` (the last round may be cut short).
pub fn replayed_share(cfg: &Config) -> f64 {
    let e = &cfg.env;
    let vector_steps = cfg.train.total_steps.div_ceil(e.n_env.max(1));
    let interval = e.reset_interval.max(1);
    let p_new = 1.0 - 1.0 / e.box_pool.max(1) as f64;
    let (mut replayed, mut all) = (0.0, 0.0);
    for r in 0..vector_steps.div_ceil(interval) {
        let len = interval.min(vector_steps - r * interval) as f64;
        replayed += len * (1.0 - p_new.powi((e.n_env * r) as i32));
        all += len;
    }
    if all > 0.0 {
        replayed / all
    } else {
        0.0
    }
}

/// Training throughput with updates, after learning started.
#[derive(Clone, Copy, Debug)]
pub struct Throughput {
    /// Environment steps per second of wall time.
    pub steps_per_s: f64,
    /// Wall time by phase, s, and their sum.
    pub phase: PhaseSecs,
    /// Wall time after learning started, s.
    pub wall_s: f64,
    /// Updates of all agents together in that time.
    pub updates: usize,
}

/// Training throughput of `steps` environment steps with updates (learning starts after one
/// batch's worth of steps; two boxes stand in for the pool: throughput does not depend on
/// which box).
pub fn training_throughput(cfg: &Config, steps: usize) -> Result<Throughput> {
    let mut cfg = cfg.clone();
    cfg.sac.learning_starts = cfg.sac.batch_size.max(cfg.env.n_env);
    cfg.env.box_pool = cfg.env.box_pool.min(2);
    let out = std::env::temp_dir().join(format!(
        "wakesteer-bench-{}-{:?}-{}-{}",
        std::process::id(),
        cfg.env.del_estimator,
        cfg.train.threads,
        cfg.train.torch_threads
    ));
    let o = train::train_steps(&cfg, "bench", &out, cfg.sac.learning_starts + steps, false);
    let _ = std::fs::remove_dir_all(&out);
    let o = o?;
    let t = o.learning_secs.max(1e-9);
    Ok(Throughput {
        steps_per_s: o.learning_steps as f64 / t,
        phase: o.phase_secs,
        wall_s: t,
        updates: o.learning_updates,
    })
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
    let mut nothing = || Vec::new();
    Ok(update_secs_between(
        cfg,
        cost_critics,
        torch_threads,
        updates,
        repeats,
        &mut nothing,
    )?
    .0)
}

/// [`update_secs`], with `between()` measured before each timing, in turn with it, and the
/// median of each value it returns: what is compared with the update (a GEMM rate) then
/// reads the same minutes of a host whose speed drifts (the Rust 256^3 rate read 106-166
/// GFLOP/s in different minutes of one day here). `between` may change libtorch's thread
/// count if it restores it.
pub fn update_secs_between(
    cfg: &Config,
    cost_critics: bool,
    torch_threads: i32,
    updates: usize,
    repeats: usize,
    between: &mut dyn FnMut() -> Vec<f64>,
) -> Result<(f64, Vec<f64>)> {
    use crate::sac::Agents;
    use tch::{Kind, Tensor};
    let previous = tch::get_num_threads();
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
        critic_obs: None,
    };
    for _ in 0..updates.clamp(2, 20) {
        agents.update(&batch, 0.5);
    }
    let mut others: Vec<Vec<f64>> = Vec::new();
    let mut times: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            for (i, v) in between().into_iter().enumerate() {
                if others.len() <= i {
                    others.push(Vec::new());
                }
                others[i].push(v);
            }
            let t = std::time::Instant::now();
            for _ in 0..updates.max(1) {
                agents.update(&batch, 0.5);
            }
            t.elapsed().as_secs_f64() / updates.max(1) as f64
        })
        .collect();
    tch::set_num_threads(previous);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    Ok((median(&mut times), others.iter_mut().map(median).collect()))
}

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// The training config.
    pub config: PathBuf,
    /// Environment steps timed after learning starts.
    pub steps: usize,
    /// Environment steps timed per DEL estimator (one environment, no updates).
    pub env_steps: usize,
    /// Also time training with the rainflow estimator.
    pub rainflow_training: bool,
    /// A Python with torch for the PyTorch baseline (None: skipped, and said so).
    pub python: Option<PathBuf>,
    /// The baseline script.
    pub pytorch_script: PathBuf,
    /// Also measure MKL's native kernels in a child process.
    pub native: bool,
}

/// One update of the agents, measured and accounted.
#[derive(Clone, Copy, Debug)]
pub struct UpdateCost {
    /// libtorch threads.
    pub threads: usize,
    /// Q networks per agent (2; 4 with cost critics).
    pub critics: usize,
    /// Wall time of one update of every agent together, s.
    pub secs: f64,
    /// GEMM FLOPs of one agent update (the critics' weight gradients in the actor loss are
    /// not computed, so not counted).
    pub flops_per_agent: u64,
    /// Agents.
    pub agents: usize,
    /// The 256^3 GEMM rate of MKL (through libtorch) with the same threads, measured in turn
    /// with this update's timings (median), GFLOP/s.
    pub gemm_gflops: f64,
    /// The same for the Rust products (`fma_gemm.rs`), GFLOP/s.
    pub rust_gemm_gflops: f64,
    /// The Rust products' rate on the critics' grouped shape with operands from L3
    /// ([`rust_grouped_gemm_gflops`], six groups of 256^3), measured in turn with this
    /// update's timings (Rust-product updates only), GFLOP/s.
    pub rust_grouped_gflops: Option<f64>,
    /// Whether the update ran its wide products in Rust (the default) or through MKL.
    pub rust_products: bool,
}

impl UpdateCost {
    /// Per agent, ms.
    pub fn ms_per_agent(&self) -> f64 {
        self.secs * 1e3 / self.agents as f64
    }
    /// Achieved GFLOP/s.
    pub fn gflops(&self) -> f64 {
        self.flops_per_agent as f64 * self.agents as f64 / self.secs / 1e9
    }
    /// The GEMM rate of the products this update ran with, GFLOP/s.
    pub fn own_gemm_gflops(&self) -> f64 {
        if self.rust_products {
            self.rust_gemm_gflops
        } else {
            self.gemm_gflops
        }
    }
    /// Achieved rate over the GEMM rate of the products it ran with.
    pub fn efficiency(&self) -> f64 {
        self.gflops() / self.own_gemm_gflops()
    }
}

/// Everything `trainer bench` measured.
#[derive(Clone, Debug)]
pub struct BenchReport {
    /// The config file and what it sets.
    pub config: PathBuf,
    /// Its settings.
    pub cfg: Config,
    /// `MKL_CBWR` of this process.
    pub mkl_cbwr: String,
    /// Training throughput as configured.
    pub training: Throughput,
    /// The same with `train.overlap_updates` the other way (the environments stepping while
    /// the agents update, or not), measured right after.
    pub training_other_loop: Throughput,
    /// Updates: (1 thread, configured threads) x (reward critics, with cost critics).
    /// Training throughput with the other products (MKL's when the Rust ones are the
    /// default, `WAKESTEER_PRODUCTS`).
    pub training_other_products: Throughput,
    pub updates: Vec<UpdateCost>,
    /// The PyTorch baseline at 1 thread and at the configured threads, or why not.
    pub pytorch: std::result::Result<Vec<PytorchTiming>, String>,
    /// Native kernels (child process): training steps/s and update ms (all agents), or why
    /// not.
    pub native: Option<std::result::Result<(f64, f64), String>>,
    /// (spin-up s, step s) for the surrogate and the rainflow estimator.
    pub env_cost: [(f64, f64); 2],
    /// Training steps/s with the rainflow estimator.
    pub rainflow_training: Option<f64>,
    /// The replayed baseline farm against simulating it.
    pub replay: ReplayCost,
}

/// The native-kernel child's one line: `<training steps/s> <update ms of all agents>`.
pub fn native_line(cfg: &Config, steps: usize) -> Result<String> {
    let t = training_throughput(cfg, steps)?;
    let u = update_secs(cfg, false, cfg.train.torch_threads, 20, 5)?;
    Ok(format!("{} {}", t.steps_per_s, u * 1e3))
}

/// Measure everything [`BenchOptions`] asks for.
pub fn run(opts: &BenchOptions) -> Result<BenchReport> {
    let (cfg, _) = Config::load(&opts.config)?;
    let training = training_throughput(&cfg, opts.steps)?;
    let mut other = cfg.clone();
    other.train.overlap_updates = !cfg.train.overlap_updates;
    let training_other_loop = training_throughput(&other, opts.steps)?;
    // The same loop with MKL's products, what the Rust products replaced.
    let rust_default = crate::group_mlp::rust_products();
    crate::group_mlp::set_rust_products(!rust_default);
    let training_other_products = training_throughput(&cfg, opts.steps);
    crate::group_mlp::set_rust_products(rust_default);
    let training_other_products = training_other_products?;
    let agents = cfg.env.n_turbines;
    let threads = cfg.train.torch_threads.max(1) as usize;
    let mut thread_counts = vec![1];
    if threads > 1 {
        thread_counts.push(threads);
    }
    let mut updates = Vec::new();
    for &t in &thread_counts {
        // The Rust products with 2 and 4 critics, then MKL's with 2 (what they replaced);
        // both 256^3 rates measured in turn with each (`update_secs_between`).
        for (critics, rust) in [(2usize, true), (4, true), (2, false)] {
            crate::group_mlp::set_rust_products(rust);
            let mut rates = || {
                let mut r = vec![gemm_gflops(256, t, 0.3), rust_gemm_gflops(256, t, 0.3)];
                if rust {
                    r.push(rust_grouped_gemm_gflops(256, 6, t, 0.3));
                }
                r
            };
            let measured = update_secs_between(&cfg, critics == 4, t as i32, 20, 7, &mut rates);
            crate::group_mlp::set_rust_products(rust_default);
            let (secs, rates) = measured?;
            let (gemm, rust_gemm) = (rates[0], rates[1]);
            let rust_grouped = rates.get(2).copied();
            let f = sac_update_flops(
                wakesteer_export::runtime::OBS_DIM as i64,
                cfg.sac.hidden,
                cfg.sac.batch_size as i64,
                cfg.sac.policy_frequency,
                critics,
            );
            updates.push(UpdateCost {
                threads: t,
                critics,
                secs,
                flops_per_agent: f.total(false),
                agents,
                gemm_gflops: gemm,
                rust_gemm_gflops: rust_gemm,
                rust_grouped_gflops: rust_grouped,
                rust_products: rust,
            });
        }
    }
    let pytorch = match &opts.python {
        None => Err(
            "no Python with torch (scripts/setup-torch-python.sh makes one; pass --python)".into(),
        ),
        Some(py) => thread_counts
            .iter()
            .map(|&t| pytorch_baseline(py, &opts.pytorch_script, t, &[]).map_err(|e| e.to_string()))
            .collect(),
    };
    let native = opts.native.then(|| native_child(opts));
    let env_cost = [
        env_step_cpu_s(&cfg, DelEstimator::Surrogate, opts.env_steps)?,
        env_step_cpu_s(&cfg, DelEstimator::Rainflow, opts.env_steps)?,
    ];
    let replay = replay_cost(&cfg, opts.env_steps)?;
    let rainflow_training =
        if opts.rainflow_training && cfg.env.del_estimator != DelEstimator::Rainflow {
            let mut c = cfg.clone();
            c.env.del_estimator = DelEstimator::Rainflow;
            Some(training_throughput(&c, opts.steps)?.steps_per_s)
        } else {
            None
        };
    Ok(BenchReport {
        config: opts.config.clone(),
        cfg,
        mkl_cbwr: std::env::var("MKL_CBWR").unwrap_or_else(|_| "(unset: native)".into()),
        training,
        training_other_loop,
        training_other_products,
        updates,
        pytorch,
        native,
        env_cost,
        rainflow_training,
        replay,
    })
}

/// The same bench's training throughput and update time with MKL's own kernel choice, in a
/// child process (`trainer bench --native-child`).
fn native_child(opts: &BenchOptions) -> std::result::Result<(f64, f64), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = std::process::Command::new(exe)
        .args([
            "bench",
            "--native-child",
            "--steps",
            &opts.steps.to_string(),
            "--config",
        ])
        .arg(&opts.config)
        .env_remove("MKL_CBWR")
        .env("WAKESTEER_NATIVE_KERNELS", "1")
        .stderr(std::process::Stdio::null())
        .output()
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Vec<f64> = text
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect();
    match v.as_slice() {
        [sps, ms] => Ok((*sps, *ms)),
        _ => Err(format!("the child printed {text:?}")),
    }
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.cfg;
        let full = c.train.total_steps as f64;
        let t = &self.training;
        writeln!(
            f,
            "trainer bench ({}: {} agents x {} envs, batch {}, {} update(s) per vector step, DEL from the {:?}, {} worker / {} libtorch threads, MKL_CBWR={})",
            self.config.display(),
            c.env.n_turbines,
            c.env.n_env,
            c.sac.batch_size,
            c.train.updates_per_step,
            c.env.del_estimator,
            c.train.threads,
            c.train.torch_threads,
            self.mkl_cbwr
        )?;
        writeln!(
            f,
            "  training: {:.1} environment steps/s with updates; projected full run ({} steps): {:.1} min",
            t.steps_per_s,
            c.train.total_steps,
            full / t.steps_per_s / 60.0
        )?;
        let p = &t.phase;
        let w = t.wall_s.max(1e-9);
        writeln!(
            f,
            "  wall time: acting {:.1} %, stepping {:.1} %, storing {:.1} %, sampling {:.1} %, updating {:.1} %, other {:.1} %; {:.2} ms per update of all agents in training",
            100.0 * p.acting / w,
            100.0 * p.stepping / w,
            100.0 * p.storing / w,
            100.0 * p.sampling / w,
            100.0 * p.updating / w,
            100.0 * p.other / w,
            1e3 * p.updating / t.updates.max(1) as f64
        )?;
        let o = &self.training_other_loop;
        writeln!(
            f,
            "  with train.overlap_updates = {} (environments {} the update): {:.1} environment steps/s ({:.2}x), projected {:.1} min; stepping beyond the update {:.1} % of its wall time",
            !c.train.overlap_updates,
            if c.train.overlap_updates { "stepping before" } else { "stepping during" },
            o.steps_per_s,
            o.steps_per_s / t.steps_per_s,
            full / o.steps_per_s / 60.0,
            100.0 * o.phase.stepping / o.wall_s.max(1e-9)
        )?;
        let op = &self.training_other_products;
        writeln!(
            f,
            "  with {} products instead: {:.1} environment steps/s ({:.2}x), projected {:.1} min; {:.2} ms per update of all agents in training",
            if crate::group_mlp::rust_products() { "MKL's" } else { "the Rust" },
            op.steps_per_s,
            op.steps_per_s / t.steps_per_s,
            full / op.steps_per_s / 60.0,
            1e3 * op.phase.updating / op.updates.max(1) as f64
        )?;
        let mut rates_shown = Vec::new();
        for u in &self.updates {
            if !rates_shown.contains(&u.threads) {
                rates_shown.push(u.threads);
                writeln!(
                    f,
                    "  256^3 GEMM rate, {} thread(s), in turn with the next update's timings: Rust products (fma_gemm, {:?}) {:.1} GFLOP/s, MKL through libtorch {:.1} GFLOP/s ({:.2}x)",
                    u.threads,
                    crate::fma_gemm::best_path(),
                    u.rust_gemm_gflops,
                    u.gemm_gflops,
                    u.rust_gemm_gflops / u.gemm_gflops
                )?;
            }
            let before = (!u.rust_products).then(|| {
                self.updates
                    .iter()
                    .find(|r| r.rust_products && r.threads == u.threads && r.critics == u.critics)
                    .map_or(String::new(), |r| {
                        format!("; the Rust products are {:.2}x faster", u.secs / r.secs)
                    })
            });
            writeln!(
                f,
                "  update, {} critics per agent, {} thread(s), {} products: {:.2} ms for all {} agents = {:.2} ms per agent; {:.3} GFLOP per agent -> {:.1} GFLOP/s = {:.0} % of the 256^3 GEMM rate of those products ({:.1} GFLOP/s, same threads, measured in turn with it){}{}",
                u.critics,
                u.threads,
                if u.rust_products { "Rust" } else { "MKL" },
                u.secs * 1e3,
                u.agents,
                u.ms_per_agent(),
                u.flops_per_agent as f64 / 1e9,
                u.gflops(),
                100.0 * u.efficiency(),
                u.own_gemm_gflops(),
                if u.rust_products {
                    format!(
                        ", {:.0} % of MKL's{}",
                        100.0 * u.gflops() / u.gemm_gflops,
                        u.rust_grouped_gflops.map_or(String::new(), |g| format!(
                            "; {:.0} % of the Rust products' rate on six groups of 256^3 \
                             with their operands in L3, as the update meets them ({:.1} \
                             GFLOP/s, in turn)",
                            100.0 * u.gflops() / g,
                            g
                        ))
                    )
                } else {
                    String::new()
                },
                before.unwrap_or_default()
            )?;
        }
        match &self.pytorch {
            Ok(ts) => {
                for p in ts {
                    let ours = self.updates.iter().find(|u| {
                        u.rust_products && u.threads == p.threads && u.critics == p.critics
                    });
                    write!(
                        f,
                        "  PyTorch baseline (CleanRL-style, torch {}, {} critics, {} thread(s), MKL_CBWR={}): {:.2} ms per agent update",
                        p.torch_version,
                        p.critics,
                        p.threads,
                        p.mkl_cbwr.as_deref().unwrap_or("(unset)"),
                        p.ms_median
                    )?;
                    match ours {
                        Some(u) => writeln!(
                            f,
                            "; wakesteer {:.2} ms: {:.2}x faster",
                            u.ms_per_agent(),
                            p.ms_median / u.ms_per_agent()
                        )?,
                        None => writeln!(f)?,
                    }
                }
            }
            Err(why) => writeln!(f, "  PyTorch baseline: not run ({why})")?,
        }
        match &self.native {
            Some(Ok((sps, ms))) => writeln!(
                f,
                "  MKL's native kernels (child process, same bench): {sps:.1} environment steps/s ({:.2}x the portable path), {ms:.2} ms per update of all agents; full run {:.1} min",
                sps / t.steps_per_s,
                full / sps / 60.0
            )?,
            Some(Err(why)) => writeln!(f, "  native-kernel comparison failed: {why}")?,
            None => {}
        }
        let [(spin_s, sur), (spin_r, rf)] = self.env_cost;
        writeln!(
            f,
            "  developed-flow spin-up + warm-up of one box (once per box, cached), CPU: {:.0} ms (surrogate), {:.0} ms (rainflow); for the pool of {}: {:.1} s / {:.1} s",
            spin_s * 1e3,
            spin_r * 1e3,
            c.env.box_pool,
            spin_s * c.env.box_pool as f64,
            spin_r * c.env.box_pool as f64
        )?;
        writeln!(
            f,
            "  one environment step (both farms, 10 s, DELs, reward), CPU: surrogate {:.2} ms, rainflow {:.2} ms ({:.1}x the surrogate)",
            sur * 1e3,
            rf * 1e3,
            rf / sur
        )?;
        // The throughput window above holds no episode boundary, so none of its episodes
        // replays; a full run's do in the expected share, which saves that share of the
        // stepping's wall time times the replay's saving per step.
        let r = &self.replay;
        let saving = (1.0 - r.replayed_step_s / r.simulated_step_s.max(1e-12)).max(0.0);
        let minutes = full / t.steps_per_s / 60.0;
        let stepping = p.stepping / w;
        writeln!(
            f,
            "  replaying the greedy baseline farm on a box drawn again: one environment step {:.2} ms of CPU against {:.2} ms simulated ({:.2}x); expected in {:.0} % of a full run's steps, so the full run projects to {:.1} min with it",
            r.replayed_step_s * 1e3,
            r.simulated_step_s * 1e3,
            r.simulated_step_s / r.replayed_step_s.max(1e-12),
            100.0 * r.replayed_share,
            minutes * (1.0 - stepping * r.replayed_share * saving)
        )?;
        if let Some(sps_rf) = self.rainflow_training {
            writeln!(
                f,
                "  training with del_estimator = \"rainflow\": {sps_rf:.1} environment steps/s ({:.2}x the surrogate's), full run {:.1} min",
                sps_rf / t.steps_per_s,
                full / sps_rf / 60.0
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The expected replayed share: none with one round, all but the first round with a
    /// pool of one box, and the paper run's (15 environments, 60 boxes, 7.5 rounds) by the
    /// formula written out.
    #[test]
    fn replayed_share_counts_the_boxes_drawn_again() {
        let mut c = Config::default();
        c.env.n_env = 15;
        c.env.box_pool = 60;
        c.env.reset_interval = 1333;
        c.train.total_steps = 15 * 1333;
        assert_eq!(replayed_share(&c), 0.0);
        c.env.box_pool = 1;
        c.train.total_steps = 15 * 1333 * 4;
        assert!((replayed_share(&c) - 0.75).abs() < 1e-12);
        c.env.box_pool = 60;
        c.train.total_steps = 150_000;
        let (steps, rounds) = (10_000usize, 8usize);
        let want: f64 = (0..rounds)
            .map(|r| {
                let len = 1333.min(steps - r * 1333) as f64;
                len * (1.0 - (59.0f64 / 60.0).powi(15 * r as i32))
            })
            .sum::<f64>()
            / steps as f64;
        assert!((replayed_share(&c) - want).abs() < 1e-12);
        assert!((0.45..0.55).contains(&want), "{want}");
    }
}
