//! The per-agent replay buffer (a ring of transitions, raw f32) and the agents' stacked
//! minibatches, sampled with a seeded RNG; saved and loaded raw for checkpoints.

use crate::error::{malformed, IoAt, Result};
use tch::Tensor;

/// Every agent's minibatch, stacked: obs `[N, B, 6]`, actions, rewards, costs `[N, B, 1]`,
/// next obs, dones; with the cost input, the critics' observations `[N, B, 7]`.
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
    /// The critics' observations when they read the cost (`lagrangian.critic_sees_cost`):
    /// the observation and the measured cost at the step's start, and the next observation
    /// and the step's cost. `None`: the critics read `obs` and `next_obs`.
    pub critic_obs: Option<(Tensor, Tensor)>,
}

/// One transition of one agent.
pub struct Transition<'a> {
    /// Observation at the step's start.
    pub obs: &'a [f32],
    /// Action taken.
    pub action: f32,
    /// Reward.
    pub reward: f32,
    /// Constraint cost measured at the step's start (the previous step's cost; 0 at an
    /// episode's start), 0 when unused.
    pub cost_before: f32,
    /// Constraint cost of the step, 0 when unused.
    pub cost: f32,
    /// Observation after the step.
    pub next_obs: &'a [f32],
    /// Terminal (never for truncations).
    pub done: bool,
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
    costs_before: Vec<f32>,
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
            costs_before: vec![0.0; cap],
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

    /// Add one transition.
    pub fn push(&mut self, t: Transition) {
        let d = self.obs_dim;
        let h = self.head;
        self.obs[h * d..(h + 1) * d].copy_from_slice(&t.obs[..d]);
        self.next_obs[h * d..(h + 1) * d].copy_from_slice(&t.next_obs[..d]);
        self.actions[h] = t.action;
        self.rewards[h] = t.reward;
        self.costs[h] = t.cost;
        self.dones[h] = if t.done { 1.0 } else { 0.0 };
        self.costs_before[h] = t.cost_before;
        self.head = (self.head + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }

    /// Write the buffer (capacity, length, head, then the arrays obs, next obs, actions,
    /// rewards, costs, dones, costs before the step as f32 LE) to `path`.
    pub fn save(&self, path: &std::path::Path) -> std::io::Result<()> {
        let mut out = Vec::with_capacity(24 + 4 * (self.len * (2 * self.obs_dim + 5)));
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
            &self.costs_before[..n],
        ] {
            for v in arr {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        std::fs::write(path, out)
    }

    /// Read what [`ReplayBuffer::save`] wrote (the capacity must match). A file without the
    /// costs-before column (written before it existed) reads with those costs 0.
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
        let columns = |extra: usize| 24 + 4 * len * (2 * d + extra);
        if cap != self.cap || len > cap || (b.len() != columns(5) && b.len() != columns(4)) {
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
            &mut self.costs_before[..len],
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
/// per array; `with_costs` adds the costs, `critic_sees_cost` (with them) the critics'
/// observations with the cost appended. The draws do not depend on either flag.
pub fn sample_stacked(
    buffers: &[ReplayBuffer],
    n: usize,
    with_costs: bool,
    critic_sees_cost: bool,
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
    let obs = stack(&|b| &b.obs, d);
    let next_obs = stack(&|b| &b.next_obs, d);
    let costs = with_costs.then(|| stack(&|b| &b.costs, 1));
    Batch {
        actions: stack(&|b| &b.actions, 1),
        rewards: stack(&|b| &b.rewards, 1),
        dones: stack(&|b| &b.dones, 1),
        critic_obs: costs.as_ref().filter(|_| critic_sees_cost).map(|cost| {
            let before = stack(&|b| &b.costs_before, 1);
            (
                Tensor::cat(&[&obs, &before], 2),
                Tensor::cat(&[&next_obs, cost], 2),
            )
        }),
        obs,
        costs,
        next_obs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn filled() -> ReplayBuffer {
        let mut b = ReplayBuffer::new(8, 2);
        for k in 0..3 {
            let x = k as f32;
            b.push(Transition {
                obs: &[x, -x],
                action: 0.1 * x,
                reward: 1.0 + x,
                cost_before: 0.5 * x,
                cost: 0.5 * (x + 1.0),
                next_obs: &[x + 1.0, -x - 1.0],
                done: false,
            });
        }
        b
    }

    #[test]
    fn the_critics_observation_appends_the_cost_before_and_after_the_step() {
        let b = filled();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let batch = sample_stacked(std::slice::from_ref(&b), 5, true, true, &mut rng);
        let (o, next) = batch.critic_obs.expect("asked for");
        assert_eq!(o.size(), vec![1, 5, 3]);
        for j in 0..5 {
            let x = o.double_value(&[0, j, 0]);
            assert_eq!(o.double_value(&[0, j, 2]), 0.5 * x);
            assert_eq!(next.double_value(&[0, j, 0]), x + 1.0);
            assert_eq!(next.double_value(&[0, j, 2]), 0.5 * (x + 1.0));
        }
        // The same draws with and without it.
        let mut rng2 = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let plain = sample_stacked(std::slice::from_ref(&b), 5, true, false, &mut rng2);
        assert!(plain.critic_obs.is_none());
        assert!(plain.obs.equal(&batch.obs));
    }

    #[test]
    fn a_buffer_file_without_the_costs_before_still_loads() {
        let b = filled();
        let dir = std::env::temp_dir().join(format!("wakesteer-replay-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (new, old) = (dir.join("new.bin"), dir.join("old.bin"));
        b.save(&new).unwrap();
        let bytes = std::fs::read(&new).unwrap();
        // The layout before the column existed: the same file less its last array.
        std::fs::write(&old, &bytes[..bytes.len() - 4 * b.len()]).unwrap();
        let (mut a, mut c) = (ReplayBuffer::new(8, 2), ReplayBuffer::new(8, 2));
        a.load(&new).unwrap();
        c.load(&old).unwrap();
        assert_eq!(a.costs_before[..3], [0.0, 0.5, 1.0]);
        assert_eq!(c.costs_before[..3], [0.0; 3]);
        assert_eq!(
            (a.obs.clone(), a.costs.clone()),
            (c.obs.clone(), c.costs.clone())
        );
        // Anything else is refused.
        std::fs::write(&old, &bytes[..bytes.len() - 2]).unwrap();
        assert!(c.load(&old).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
