//! A tiny training config (2 environments on 256 x 32 x 32 boxes, 16-wide networks) and the
//! metrics comparison the determinism tests share.

use std::path::Path;
use wakesteer_trainer::config::{Config, DeltaMax};

/// The tiny config, its boxes cached under `cache`.
pub fn tiny(cache: &Path) -> Config {
    let mut c = Config::default();
    c.env.n_env = 2;
    c.env.box_pool = 2;
    c.env.box_grid = [256, 32, 32];
    c.env.box_spacing_m = [8.0, 8.0, 8.0];
    c.env.box_cache = cache.display().to_string();
    c.env.reset_interval = 3;
    c.env.warmup_steps = 2;
    c.env.window_len = 3;
    c.env.delta_max = DeltaMax::Pct(10.0);
    c.env.surrogate = concat!(env!("CARGO_MANIFEST_DIR"), "/../sim/data/del_surrogate.bin").into();
    c.sac.hidden = 16;
    c.sac.batch_size = 8;
    c.sac.buffer_size = 500;
    c.sac.learning_starts = 8;
    c.train.updates_per_step = 2;
    c
}

/// The tiny config trained by the Lagrangian method (with the yaw-activity term).
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn tiny_lagrangian(cache: &Path) -> Config {
    let mut c = tiny(cache);
    c.train.constraint = wakesteer_trainer::config::ConstraintMethod::Lagrangian;
    c.train.yaw_travel_cost = 0.01;
    // Lambda starts at 0.5 and moves from the first step on (the tiny farm's Delta stays
    // near 0, under the target: it decays), so a short run exercises its state.
    c.lagrangian.warmup_steps = 1;
    c.lagrangian.lambda_init = 0.5;
    // One of the two environments acts deterministically and feeds the multiplier.
    c.lagrangian.probe_envs = 1;
    c
}

/// The metrics file without its wall-clock throughput column (`env_steps_per_s`).
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn metrics_without_throughput(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let skip = header.iter().position(|c| *c == "env_steps_per_s").unwrap();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, v)| v)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}
