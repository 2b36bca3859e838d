//! The per-agent replay buffer (a ring of transitions, raw f32) and the agents' stacked
//! minibatches, sampled with a seeded RNG; saved and loaded raw for checkpoints.

use crate::error::{malformed, IoAt, Result};
use tch::Tensor;

/// Every agent's minibatch, stacked: obs `[N, B, 6]`, actions, rewards, costs `[N, B, 1]`,
/// next obs, dones.
pub struct Batch {
    /// Observations.
    pub obs: Tensor,
    /// Actions.
    pub actions: Tensor,
    /// Rewards.
    pub rewards: Tensor,
    /// Constraint costs (the Lagrangian method's; `None` when no learner reads them).
    pub costs: Option<Tensor>,
    /// Next observations.
    pub next_obs: Tensor,
    /// 1 for terminal transitions (never for truncations).
    pub dones: Tensor,
}

/// Per-agent replay buffer (ring), sampled with a seeded RNG.
pub struct ReplayBuffer {
    cap: usize,
    obs_dim: usize,
    len: usize,
    head: usize,
    obs: Vec<f32>,
    next_obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    costs: Vec<f32>,
    dones: Vec<f32>,
}

impl ReplayBuffer {
    /// Capacity `cap` transitions.
    pub fn new(cap: usize, obs_dim: usize) -> Self {
        ReplayBuffer {
            cap,
            obs_dim,
            len: 0,
            head: 0,
            obs: vec![0.0; cap * obs_dim],
            next_obs: vec![0.0; cap * obs_dim],
            actions: vec![0.0; cap],
            rewards: vec![0.0; cap],
            costs: vec![0.0; cap],
            dones: vec![0.0; cap],
        }
    }

    /// Stored transitions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Add one transition (`cost`: the constraint cost of the step, 0 when unused).
    pub fn push(
        &mut self,
        obs: &[f32],
        action: f32,
        reward: f32,
        cost: f32,
        next_obs: &[f32],
        done: bool,
    ) {
        let d = self.obs_dim;
        let h = self.head;
        self.obs[h * d..(h + 1) * d].copy_from_slice(&obs[..d]);
        self.next_obs[h * d..(h + 1) * d].copy_from_slice(&next_obs[..d]);
        self.actions[h] = action;
        self.rewards[h] = reward;
        self.costs[h] = cost;
        self.dones[h] = if done { 1.0 } else { 0.0 };
        self.head = (self.head + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }

    /// Write the buffer (capacity, length, head, then the arrays obs, next obs, actions,
    /// rewards, costs, dones as f32 LE) to `path`.
    pub fn save(&self, path: &std::path::Path) -> std::io::Result<()> {
        let mut out = Vec::with_capacity(24 + 4 * (self.len * (2 * self.obs_dim + 4)));
        for v in [self.cap as u64, self.len as u64, self.head as u64] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let n = self.len;
        let d = self.obs_dim;
        for arr in [
            &self.obs[..n * d],
            &self.next_obs[..n * d],
            &self.actions[..n],
            &self.rewards[..n],
            &self.costs[..n],
            &self.dones[..n],
        ] {
            for v in arr {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        std::fs::write(path, out)
    }

    /// Read what [`ReplayBuffer::save`] wrote (the capacity must match).
    pub fn load(&mut self, path: &std::path::Path) -> Result<()> {
        let b = std::fs::read(path).at(path)?;
        let u = |i: usize| {
            b.get(8 * i..8 * i + 8)
                .map(|s| u64::from_le_bytes(s.try_into().unwrap()) as usize)
        };
        let (cap, len, head) = (
            u(0).ok_or_else(|| malformed(path, "short buffer file"))?,
            u(1).ok_or_else(|| malformed(path, "short buffer file"))?,
            u(2).ok_or_else(|| malformed(path, "short buffer file"))?,
        );
        let d = self.obs_dim;
        if cap != self.cap || len > cap || b.len() != 24 + 4 * len * (2 * d + 4) {
            return Err(malformed(
                path,
                "replay buffer file does not match the config",
            ));
        }
        let mut vals = b[24..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
        for arr in [
            &mut self.obs[..len * d],
            &mut self.next_obs[..len * d],
            &mut self.actions[..len],
            &mut self.rewards[..len],
            &mut self.costs[..len],
            &mut self.dones[..len],
        ] {
            for v in arr.iter_mut() {
                *v = vals.next().unwrap_or(0.0);
            }
        }
        self.len = len;
        self.head = head;
        Ok(())
    }

    /// Append the rows `idx` of one array of width `w` to `out`.
    fn gather(out: &mut Vec<f32>, src: &[f32], w: usize, idx: &[usize]) {
        for &i in idx {
            out.extend_from_slice(&src[i * w..(i + 1) * w]);
        }
    }
}

/// One uniform minibatch of `n` transitions per agent (agent `i` from `buffers[i]`, its
/// indices drawn from `rng` in agent order), stacked into `[N, n, .]` tensors with one copy
/// per array; `with_costs` adds the costs.
pub fn sample_stacked(
    buffers: &[ReplayBuffer],
    n: usize,
    with_costs: bool,
    rng: &mut impl rand::Rng,
) -> Batch {
    let agents = buffers.len();
    let d = buffers.first().map_or(0, |b| b.obs_dim);
    let idx: Vec<Vec<usize>> = buffers
        .iter()
        .map(|b| (0..n).map(|_| rng.gen_range(0..b.len)).collect())
        .collect();
    let stack = |pick: &dyn Fn(&ReplayBuffer) -> &[f32], w: usize| {
        let mut v = Vec::with_capacity(agents * n * w);
        for (b, idx) in buffers.iter().zip(&idx) {
            ReplayBuffer::gather(&mut v, pick(b), w, idx);
        }
        Tensor::from_slice(&v).view([agents as i64, n as i64, w as i64])
    };
    Batch {
        obs: stack(&|b| &b.obs, d),
        actions: stack(&|b| &b.actions, 1),
        rewards: stack(&|b| &b.rewards, 1),
        costs: with_costs.then(|| stack(&|b| &b.costs, 1)),
        next_obs: stack(&|b| &b.next_obs, d),
        dones: stack(&|b| &b.dones, 1),
    }
}
