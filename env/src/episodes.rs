//! Where episodes come from: the config's pool of turbulence boxes (generated once and
//! cached on disk), the farm models and the DEL surrogate the environments share, and each
//! box's developed flow (spun up once, then cloned: the same box always gives the same
//! state). The trainer's environments and the Python package's draw their episodes here, so
//! both start from the same states bit for bit.

use crate::baseline_replay::BaselineTrack;
use crate::config::{Config, DelEstimator, EnvConfig};
use crate::env::{farm_config, FarmEnv};
use crate::error::Result;
use rand::Rng;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use wakesteer_sim::loads::surrogate::DelSurrogate;
use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::{FarmModels, TurbulenceBox};

/// The box spec of a config: its farm spec's generated box ([`wakesteer_sim::FarmSpec::box_spec`]).
pub fn box_spec(cfg: &Config) -> BoxSpec {
    crate::env::farm_spec(&cfg.env).box_spec()
}

/// Open (or generate and cache) box `seed` of the config's pool.
pub fn pool_box(cfg: &Config, seed: u64) -> Result<Arc<TurbulenceBox>> {
    let (b, _) = pool::get_or_generate(Path::new(&cfg.env.box_cache), &box_spec(cfg), seed)?;
    Ok(b.shared())
}

/// The episode source of one config.
pub struct Episodes {
    cfg: Config,
    env: EnvConfig,
    /// Pool box `k` once opened (box seed `env.box_seed + k`).
    boxes: Vec<Option<Arc<TurbulenceBox>>>,
    models: Arc<FarmModels>,
    surrogate: Arc<DelSurrogate>,
    loads: bool,
    developed: HashMap<usize, FarmEnv>,
    /// Replay each box's baseline farm once an episode on it has recorded it.
    replay_baselines: bool,
    /// The recorded baseline farm of each box (`baseline_replay.rs`).
    baselines: HashMap<usize, Arc<BaselineTrack>>,
}

impl Episodes {
    /// The pool of `cfg` (boxes `env.box_seed ..` + `env.box_pool`, generated if not
    /// cached; `progress` is called after each), the farm models seeded by `train.seed`
    /// (the added-turbulence field), and the surrogate.
    pub fn new(cfg: &Config, mut progress: impl FnMut()) -> Result<Self> {
        let mut s = Self::lazy(cfg)?;
        for k in 0..s.boxes.len() {
            s.open_box(k)?;
            progress();
        }
        Ok(s)
    }

    /// As [`Episodes::new`], opening (or generating) each box only when an episode first
    /// needs it: a Python user who steps one environment does not wait for a pool of 60.
    pub fn lazy(cfg: &Config) -> Result<Self> {
        let e = &cfg.env;
        Ok(Episodes {
            cfg: cfg.clone(),
            env: e.clone(),
            boxes: vec![None; e.box_pool],
            models: Arc::new(FarmModels::new(&farm_config(e)?, cfg.train.seed)),
            surrogate: Arc::new(DelSurrogate::open(Path::new(&e.surrogate))?),
            loads: e.del_estimator == DelEstimator::Rainflow,
            developed: HashMap::new(),
            replay_baselines: false,
            baselines: HashMap::new(),
        })
    }

    /// Record the baseline farm of each box's first complete episode and replay it in the
    /// episodes drawn on that box after it (`baseline_replay.rs`: the same bits, about 40 %
    /// less stepping). Hand each finished episode back with [`Episodes::end_episode`].
    pub fn replaying_baselines(mut self) -> Self {
        self.replay_baselines = true;
        self
    }

    /// An episode is over (truncated at the reset interval): keep its baseline farm for the
    /// box's next episodes if it recorded a complete one.
    pub fn end_episode(&mut self, env: &mut FarmEnv) {
        let (Some(k), Some(track)) = (env.pool_box(), env.take_baseline_record()) else {
            return;
        };
        if track.steps.len() >= self.env.reset_interval {
            self.baselines.entry(k).or_insert_with(|| Arc::new(track));
        }
    }

    /// Boxes whose baseline farm is recorded.
    pub fn recorded_baselines(&self) -> usize {
        self.baselines.len()
    }

    /// Boxes in the pool.
    pub fn pool_len(&self) -> usize {
        self.boxes.len()
    }

    fn open_box(&mut self, k: usize) -> Result<Arc<TurbulenceBox>> {
        if let Some(b) = &self.boxes[k] {
            return Ok(b.clone());
        }
        let b = pool_box(&self.cfg, self.env.box_seed + k as u64)?;
        self.boxes[k] = Some(b.clone());
        Ok(b)
    }

    /// A fresh episode on pool box `k` (taken modulo the pool): the box's developed flow,
    /// reset at zero yaw with the warm-up done.
    pub fn episode(&mut self, k: usize) -> Result<FarmEnv> {
        let k = k % self.boxes.len().max(1);
        let mut env = self.developed_episode(k)?;
        env.set_pool_box(k);
        if self.replay_baselines {
            match self.baselines.get(&k) {
                Some(track) => env.replay_baseline(track.clone()),
                None => env.record_baseline(),
            }
        }
        Ok(env)
    }

    fn developed_episode(&mut self, k: usize) -> Result<FarmEnv> {
        if let Some(env) = self.developed.get(&k) {
            return Ok(env.clone());
        }
        let turb = self.open_box(k)?;
        let mut env = FarmEnv::developed(
            &self.env,
            turb,
            self.models.clone(),
            self.surrogate.clone(),
            self.loads,
        )?;
        env.reset();
        self.developed.insert(k, env.clone());
        Ok(env)
    }

    /// The trainer's draw: a box index uniform over the pool from `rng`, and its episode.
    pub fn draw(&mut self, rng: &mut impl Rng) -> Result<FarmEnv> {
        let k = rng.gen_range(0..self.boxes.len());
        self.episode(k)
    }

    /// The box index of a seeded reset: the first draw of `ChaCha8Rng::seed_from_u64(seed)`
    /// (the Python environment's `reset(seed=...)`).
    pub fn box_for_seed(&self, seed: u64) -> usize {
        use rand::SeedableRng;
        rand_chacha::ChaCha8Rng::seed_from_u64(seed).gen_range(0..self.boxes.len())
    }
}

/// Step one episode of `cfg` (the box of a seeded reset, [`Episodes::box_for_seed`]) with
/// `actions` (one row per control interval, one action in [-1, 1] per agent) and write, per
/// row, the observations that follow (f32 bits as hex), the shared reward and the DEL
/// Delta (f64 bits as hex) and the truncation flag; after a truncated step the next episode
/// starts on the same box (as a seeded reset does). The reference the Python package's
/// environment is checked against bit for bit (`trainer rollout`).
pub fn rollout_csv(cfg: &Config, seed: u64, actions: &[Vec<f32>]) -> Result<String> {
    let mut episodes = Episodes::lazy(cfg)?;
    let k = episodes.box_for_seed(seed);
    let mut env = episodes.episode(k)?;
    let hex_obs = |obs: &[[f32; wakesteer_export::runtime::OBS_DIM]]| -> String {
        obs.iter()
            .flatten()
            .map(|v| format!("{:08x}", v.to_bits()))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut out = format!(
        "step,obs_bits,reward_bits,delta_bits,truncated\n0,{},,,\n",
        hex_obs(&env.observation())
    );
    for (t, a) in actions.iter().enumerate() {
        let r = env.step(a).map_err(|source| crate::error::Error::Env {
            at: format!("rollout step {}", t + 1),
            source,
        })?;
        out.push_str(&format!(
            "{},{},{:016x},{:016x},{}\n",
            t + 1,
            hex_obs(&r.obs),
            r.reward.r_total.to_bits(),
            r.reward.delta_pct.to_bits(),
            r.truncated as u8
        ));
        if r.truncated {
            env = episodes.episode(k)?;
        }
    }
    Ok(out)
}
