//! Step one developed environment of a config with random actions, the loop to run under
//! `perf record` when looking for where an environment step's time goes (no libtorch):
//!
//! ```text
//! cargo build --release -p wakesteer-env --example step_profile
//! target/release/examples/step_profile --config configs/paper.toml --steps 2000 [--rainflow]
//! ```
//!
//! It prints the CPU time per step and a digest of every value the steps returned, so that
//! a speed change can be checked for the same bits.

use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use wakesteer_env::config::Config;
use wakesteer_env::env::{farm_config, FarmEnv};
use wakesteer_env::episodes::pool_box;
use wakesteer_sim::bench::thread_cpu_s;
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::FarmModels;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = PathBuf::from("configs/paper.toml");
    let mut steps = 2000usize;
    let mut rainflow = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--config" => config = args.next().ok_or("--config needs a path")?.into(),
            "--steps" => steps = args.next().ok_or("--steps needs a count")?.parse()?,
            "--rainflow" => rainflow = true,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let (cfg, _) = Config::load(&config)?;
    let e = &cfg.env;
    let turb = pool_box(&cfg, e.box_seed)?;
    let models = Arc::new(FarmModels::new(&farm_config(e)?, 1));
    let sur = Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?);
    let mut env = FarmEnv::developed(e, turb, models, sur, rainflow)?;
    env.reset();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    // A digest of every value the steps return, so two builds can be checked for the same
    // bits (FNV-1a over the f64/f32 bits).
    let mut digest = 0xcbf2_9ce4_8422_2325u64;
    let mut mix = |bits: u64| {
        digest ^= bits;
        digest = digest.wrapping_mul(0x0100_0000_01b3);
    };
    let t0 = thread_cpu_s();
    for _ in 0..steps {
        let a: Vec<f32> = (0..e.n_turbines)
            .map(|_| rng.gen_range(-1.0..1.0))
            .collect();
        let r = env.step(&a)?;
        mix(r.reward.r_total.to_bits());
        mix(r.power_agent_kw.to_bits());
        mix(r.power_baseline_kw.to_bits());
        for v in r.surrogate.agent.iter().chain(&r.surrogate.baseline) {
            mix(v.to_bits());
        }
        for v in r
            .rainflow
            .iter()
            .flat_map(|p| p.agent.iter().chain(&p.baseline))
        {
            mix(v.to_bits());
        }
        for v in r.obs.iter().flatten() {
            mix(v.to_bits() as u64);
        }
        if r.truncated {
            env.reset();
        }
    }
    let per = (thread_cpu_s() - t0) / steps.max(1) as f64;
    println!(
        "{steps} steps: {:.3} ms of CPU per environment step, digest {digest:016x}",
        per * 1e3
    );
    Ok(())
}
