//! I-SAC: one Soft Actor-Critic learner per turbine, after CleanRL's
//! `sac_continuous_action.py`; the whole update reads top to bottom in [`Agents::update`].
//!
//! The learners are independent (each its own networks, minibatch, noise, entropy
//! coefficient and optimiser moments), but their tensors are stacked along a leading
//! "group" axis, so one update of every agent is one sequence of batched matrix products
//! (`baddbmm` over `[G, B, in] x [G, in, out]`) instead of `N` sequences of small ones.
//! Batching changes no mathematics: each agent's loss only reaches its own slice of the
//! stacked parameters, and Adam is element-wise.
//!
//! Networks (per agent): actor obs -> 256 -> 256 (ReLU) -> (mean, log-std), the log-std
//! tanh-squashed into [-5, 2], actions tanh(N(mean, std)) in [-1, 1]; `critics_per_agent`
//! Q networks (obs, action) -> 256 -> 256 -> 1 with Polyak-averaged targets: the twin reward
//! critics and, for the Lagrangian method, a twin cost critic (`docs/trainer.md`). Entropy
//! coefficient tuned toward the target entropy -|A| = -1.

use crate::adam::Adam;
use crate::config::SacConfig;
use crate::error::{Error, Result};
use tch::{Kind, Tensor};

pub use crate::replay::{Batch, ReplayBuffer};

const LOG_STD_MIN: f64 = -5.0;
const LOG_STD_MAX: f64 = 2.0;
/// Action dimension of one agent (its turbine's yaw).
pub const ACTION_DIM: i64 = 1;

/// `G` linear layers side by side: weights `[G, in, out]`, bias `[G, 1, out]`, each slice
/// initialised as PyTorch's `nn.Linear` (and so CleanRL): uniform in +-1/sqrt(fan_in).
pub struct GroupLinear {
    /// Weights, `[G, in, out]` (the transpose of `nn.Linear`'s `[out, in]`).
    pub w: Tensor,
    /// Bias, `[G, 1, out]`.
    pub b: Tensor,
}

impl GroupLinear {
    fn new(groups: i64, inputs: i64, outputs: i64) -> Self {
        let bound = 1.0 / (inputs as f64).sqrt();
        let uniform = |shape: &[i64]| {
            let mut t = Tensor::empty(shape, (Kind::Float, tch::Device::Cpu));
            let _ = t.uniform_(-bound, bound);
            t.set_requires_grad(true)
        };
        let w = uniform(&[groups, inputs, outputs]);
        let b = uniform(&[groups, 1, outputs]);
        GroupLinear { w, b }
    }

    /// `x [G, B, in] -> [G, B, out]`.
    fn forward(&self, x: &Tensor) -> Tensor {
        Self::affine(x, &self.w, &self.b)
    }

    /// Forward with the weights treated as constants: gradients reach `x` only. The actor
    /// loss needs dQ/da, never the critics' weight gradients (CleanRL computes and discards
    /// them), so this saves a third of the actor phase's arithmetic and changes no result.
    fn forward_frozen(&self, x: &Tensor) -> Tensor {
        Self::affine(x, &self.w.detach(), &self.b.detach())
    }

    /// `b + x w`, per group. A head with one or two outputs (the critics' Q, the actor's
    /// mean and log-std) is a weighted sum over the hidden units, computed element-wise:
    /// MKL's batched product with N <= 2 (and its backward, an outer product with K <= 2)
    /// runs at 2-5 GFLOP/s here, 6-10 times slower than the same sums done element-wise
    /// (`docs/trainer.md`, "Where the time goes").
    fn affine(x: &Tensor, w: &Tensor, b: &Tensor) -> Tensor {
        let outputs = w.size()[2];
        if outputs <= Self::NARROW {
            let columns: Vec<Tensor> = (0..outputs)
                .map(|o| {
                    // [G, B, in] * [G, 1, in] summed over `in` -> [G, B, 1]
                    (x * w.narrow(2, o, 1).transpose(1, 2)).sum_dim_intlist(
                        [2i64].as_slice(),
                        true,
                        Kind::Float,
                    )
                })
                .collect();
            let y = if outputs == 1 {
                columns.into_iter().next().expect("one column")
            } else {
                Tensor::cat(&columns, 2)
            };
            y + b
        } else {
            b.baddbmm(x, w, 1.0, 1.0)
        }
    }

    /// Widest layer computed element-wise by [`GroupLinear::affine`].
    const NARROW: i64 = 2;
}

/// A stack of group-linear layers with ReLU between them (none after the last).
pub struct GroupMlp {
    /// The layers, input first.
    pub layers: Vec<GroupLinear>,
}

impl GroupMlp {
    fn new(groups: i64, widths: &[i64]) -> Self {
        GroupMlp {
            layers: widths
                .windows(2)
                .map(|w| GroupLinear::new(groups, w[0], w[1]))
                .collect(),
        }
    }

    fn run(&self, x: &Tensor, frozen: bool) -> Tensor {
        let last = self.layers.len() - 1;
        let mut h = x.shallow_clone();
        for (k, l) in self.layers.iter().enumerate() {
            h = if frozen {
                l.forward_frozen(&h)
            } else {
                l.forward(&h)
            };
            if k < last {
                h = h.relu();
            }
        }
        h
    }

    /// Every parameter tensor, named `<prefix>.fc<k>.{w,b}`, in layer order.
    fn named(&self, prefix: &str) -> Vec<(String, Tensor)> {
        let mut out = Vec::new();
        for (k, l) in self.layers.iter().enumerate() {
            out.push((format!("{prefix}.fc{}.w", k + 1), l.w.shallow_clone()));
            out.push((format!("{prefix}.fc{}.b", k + 1), l.b.shallow_clone()));
        }
        out
    }

    /// Overwrite every parameter with `src`'s (same shapes), without gradient tracking.
    fn copy_from(&mut self, src: &GroupMlp) {
        tch::no_grad(|| {
            for (d, s) in self.layers.iter_mut().zip(&src.layers) {
                d.w.copy_(&s.w);
                d.b.copy_(&s.b);
            }
        });
    }
}

/// The agents' actors: the trunk and a two-column head (column 0 the mean, column 1 the
/// log-std), stacked over agents.
pub struct Actors {
    /// obs -> hidden -> hidden -> 2.
    pub net: GroupMlp,
    /// `[1, 1, obs]`, 0 at the observation features the actors ignore, 1 elsewhere (None:
    /// they read every feature). See [`Agents::ignore_actor_inputs`].
    input_mask: Option<Tensor>,
}

impl Actors {
    /// (mean, log_std) of the pre-squash Gaussian, each `[N, B, 1]`, for `obs [N, B, obs]`.
    pub fn dist(&self, obs: &Tensor) -> (Tensor, Tensor) {
        let out = match &self.input_mask {
            Some(mask) => self.net.run(&(obs * mask), false),
            None => self.net.run(obs, false),
        };
        let mean = out.narrow(2, 0, 1);
        let log_std = out.narrow(2, 1, 1).tanh();
        let log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (log_std + 1.0);
        (mean, log_std)
    }

    /// A sampled action, its log-probability and the deterministic action tanh(mean), each
    /// `[N, B, 1]`, with the standard normal draw `eps [N, B, 1]` given.
    pub fn sample_with(&self, obs: &Tensor, eps: &Tensor) -> (Tensor, Tensor, Tensor) {
        let (mean, log_std) = self.dist(obs);
        let std = log_std.exp();
        let x = &mean + &std * eps;
        let y = x.tanh();
        // log N(x; mean, std) - log(1 - tanh(x)^2 + 1e-6), the tanh change of variables.
        let log_prob = -((&x - &mean) / &std).square() * 0.5
            - &log_std
            - 0.5 * (2.0 * std::f64::consts::PI).ln();
        let squash = (y.square().neg() + (1.0 + 1e-6)).log();
        let log_prob = (log_prob - squash).sum_dim_intlist([2i64].as_slice(), true, Kind::Float);
        (y, log_prob, mean.tanh())
    }

    /// [`Actors::sample_with`] with the draw from torch's global generator.
    pub fn sample(&self, obs: &Tensor) -> (Tensor, Tensor, Tensor) {
        let s = obs.size();
        self.sample_with(obs, &standard_normal(s[0], s[1]))
    }
}

/// A `[N, B, 1]` standard normal draw from torch's global generator.
fn standard_normal(agents: i64, batch: i64) -> Tensor {
    Tensor::randn([agents, batch, 1], (Kind::Float, tch::Device::Cpu))
}

/// Losses and estimates of one update, averaged over agents, for the metrics file.
#[derive(Clone, Copy, Debug, Default)]
pub struct Losses {
    /// Mean of the two reward critics' MSE.
    pub q_loss: f64,
    /// Actor loss (last policy update).
    pub actor_loss: f64,
    /// Entropy coefficient of agent 0.
    pub alpha: f64,
    /// The cost critics' estimate on the minibatch, times (1 - gamma): a per-step cost
    /// comparable with the measured one (0 without cost critics).
    pub cost_q: f64,
}

/// Adam step counts and the update counter, what a resumed run needs besides the tensors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Actor optimiser steps.
    pub actor_steps: i64,
    /// Critic optimiser steps.
    pub critic_steps: i64,
    /// Entropy-coefficient optimiser steps (0 without autotune).
    pub alpha_steps: i64,
    /// Critic updates so far (the delayed actor update counts them).
    pub updates: i64,
}

/// Every agent's SAC learner, stacked.
pub struct Agents {
    cfg: SacConfig,
    n: i64,
    /// Inputs of a critic besides the action: the observation, and the cost with
    /// `lagrangian.critic_sees_cost`.
    critic_obs_dim: i64,
    /// Q networks per agent: 2 (twin reward critics) or 4 (and a twin cost critic).
    critics_per_agent: i64,
    /// The actors.
    pub actors: Actors,
    critics: GroupMlp,
    critics_target: GroupMlp,
    /// log alpha per agent, `[N, 1, 1]`.
    log_alpha: Tensor,
    actor_opt: Adam,
    critic_opt: Adam,
    alpha_opt: Option<Adam>,
    target_entropy: f64,
    updates: i64,
    cost_gamma: f64,
}

impl Agents {
    /// `n` learners for `obs_dim` observations and one action each; `cost_critics` adds a
    /// twin cost critic per agent (the Lagrangian method), discounted by `gamma` unless
    /// [`Agents::set_cost_gamma`] says otherwise. Initialised from torch's global generator
    /// (seed it first).
    pub fn new(cfg: &SacConfig, n: usize, obs_dim: i64, cost_critics: bool) -> Result<Self> {
        Self::with_critic_inputs(cfg, n, obs_dim, obs_dim, cost_critics)
    }

    /// [`Agents::new`] with critics that read `critic_obs_dim` values besides the action (the
    /// observation and what is appended to it: [`Batch::critic_obs`]).
    pub fn with_critic_inputs(
        cfg: &SacConfig,
        n: usize,
        obs_dim: i64,
        critic_obs_dim: i64,
        cost_critics: bool,
    ) -> Result<Self> {
        if n == 0 {
            return Err(Error::Config("I-SAC needs at least one agent".into()));
        }
        let n = n as i64;
        let h = cfg.hidden;
        let k = if cost_critics { 4 } else { 2 };
        let actors = Actors {
            net: GroupMlp::new(n, &[obs_dim, h, h, 2]),
            input_mask: None,
        };
        let critics = GroupMlp::new(n * k, &[critic_obs_dim + ACTION_DIM, h, h, 1]);
        let mut critics_target = GroupMlp::new(n * k, &[critic_obs_dim + ACTION_DIM, h, h, 1]);
        critics_target.copy_from(&critics);
        for l in &critics_target.layers {
            let _ = l.w.set_requires_grad(false);
            let _ = l.b.set_requires_grad(false);
        }
        // CleanRL: a tuned coefficient starts at alpha = 1 (log_alpha = 0); a fixed one is
        // `alpha`.
        let alpha0 = if cfg.autotune {
            cfg.alpha_init
        } else {
            cfg.alpha
        };
        let log_alpha = Tensor::full([n, 1, 1], alpha0.ln(), (Kind::Float, tch::Device::Cpu))
            .set_requires_grad(true);
        let actor_opt = Adam::new(actors.net.named("actor"), cfg.policy_lr);
        let critic_opt = Adam::new(critics.named("critic"), cfg.q_lr);
        let alpha_opt = cfg.autotune.then(|| {
            Adam::new(
                vec![("log_alpha".into(), log_alpha.shallow_clone())],
                cfg.alpha_lr,
            )
        });
        Ok(Agents {
            cfg: cfg.clone(),
            n,
            critic_obs_dim,
            critics_per_agent: k,
            actors,
            critics,
            critics_target,
            log_alpha,
            actor_opt,
            critic_opt,
            alpha_opt,
            target_entropy: -(ACTION_DIM as f64),
            updates: 0,
            cost_gamma: cfg.gamma,
        })
    }

    /// Warm start: every agent's deterministic action becomes `action[i]` (in (-1, 1)) for
    /// any observation, by zeroing the mean column of its actor's output layer and setting
    /// that column's bias to atanh(action). The log-std column and the trunk keep their
    /// initialisation, so exploration and learning start as usual, from that setting
    /// instead of from about 0 (`train.warm_start_yaw_deg`, `docs/trainer.md`).
    pub fn warm_start(&mut self, action: &[f64]) -> Result<()> {
        if action.len() as i64 != self.n || action.iter().any(|a| !a.is_finite() || a.abs() >= 1.0)
        {
            return Err(Error::Config(format!(
                "warm start: expected {} actions in (-1, 1), got {action:?}",
                self.n
            )));
        }
        let head = self.actors.net.layers.last().expect("the actor has layers");
        let mean: Vec<f32> = action.iter().map(|a| a.atanh() as f32).collect();
        let mean = Tensor::from_slice(&mean).view([self.n, 1]);
        tch::no_grad(|| {
            let _ = head.w.narrow(2, 0, 1).zero_();
            head.b.narrow(2, 0, 1).view([self.n, 1]).copy_(&mean);
        });
        Ok(())
    }

    /// The actors ignore the observation features `features` (indices): those inputs are
    /// masked out of every actor forward pass, and their first-layer weights are zeroed, so
    /// their gradients are exactly 0 and Adam leaves them at 0: the exported actor gives the
    /// same action whatever those features read (`train.actor_observes_yaw = false`). The
    /// critics keep reading them. Call before training (a checkpoint restores zeros).
    pub fn ignore_actor_inputs(&mut self, features: &[i64]) -> Result<()> {
        let first = &self.actors.net.layers[0];
        let inputs = first.w.size()[1];
        if let Some(&f) = features.iter().find(|&&f| f < 0 || f >= inputs) {
            return Err(Error::Config(format!(
                "the actors have {inputs} inputs; cannot ignore feature {f}"
            )));
        }
        let mut mask = vec![1f32; inputs as usize];
        tch::no_grad(|| {
            for &f in features {
                mask[f as usize] = 0.0;
                let _ = first.w.narrow(1, f, 1).zero_();
            }
        });
        self.actors.input_mask = Some(Tensor::from_slice(&mask).view([1, 1, inputs]));
        Ok(())
    }

    /// The cost critics' discount (default: the reward's `gamma`).
    pub fn set_cost_gamma(&mut self, gamma: f64) {
        self.cost_gamma = gamma;
    }

    /// The cost critics' discount in use.
    pub fn cost_gamma(&self) -> f64 {
        self.cost_gamma
    }

    /// Number of agents.
    pub fn len(&self) -> usize {
        self.n as usize
    }

    /// True without agents (never: [`Agents::new`] refuses it).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Whether each agent has a cost critic.
    pub fn has_cost_critics(&self) -> bool {
        self.critics_per_agent == 4
    }

    /// Entropy coefficient of agent `i`.
    pub fn alpha(&self, i: usize) -> f64 {
        self.log_alpha.exp().double_value(&[i as i64, 0, 0])
    }

    /// Every critic of every agent on `(obs, action)`: `[N, B, obs] x [N, B, 1] ->
    /// [N, K, B, 1]`, each agent's input repeated for its K critics.
    fn q_all(&self, net: &GroupMlp, obs: &Tensor, act: &Tensor, frozen: bool) -> Tensor {
        let (n, k) = (self.n, self.critics_per_agent);
        let b = obs.size()[1];
        let x = Tensor::cat(&[obs, act], 2)
            .unsqueeze(1)
            .expand([n, k, b, self.critic_obs_dim + ACTION_DIM], false)
            .reshape([n * k, b, self.critic_obs_dim + ACTION_DIM]);
        net.run(&x, frozen).view([n, k, b, 1])
    }

    /// Stochastic actions for observations `[N, E, obs]` (agent-major) -> `N x E` values in
    /// [-1, 1], agent-major; the noise comes from torch's global generator.
    pub fn act(&self, obs: &Tensor) -> Vec<f32> {
        self.act_and_mean(obs).0
    }

    /// [`Agents::act`] and the deterministic actions tanh(mean) of the same pass (what the
    /// exported policy commands), both agent-major; the same draw from the generator.
    pub fn act_and_mean(&self, obs: &Tensor) -> (Vec<f32>, Vec<f32>) {
        let (a, _, mean) = tch::no_grad(|| self.actors.sample(obs));
        let flat = |t: Tensor| {
            let t = t.contiguous().view([-1]);
            let len = t.size()[0] as usize;
            let mut v = vec![0f32; len];
            t.copy_data(&mut v, len);
            v
        };
        (flat(a), flat(mean))
    }

    /// One gradient step of every agent's critics, and of actor and alpha every
    /// `policy_frequency`-th call (then `policy_frequency` times, CleanRL / TD3 style).
    /// `lambda` is the Lagrange multiplier on the cost critic (ignored without one). The
    /// Gaussian draws come from torch's global generator, in the order used below.
    pub fn update(&mut self, b: &Batch, lambda: f64) -> Losses {
        let (n, batch) = (self.n, b.obs.size()[1]);
        let gamma = self.cfg.gamma;
        let alpha = self.log_alpha.exp().detach();
        // What the critics read: the observations, or those with the cost appended.
        let (critic_obs, critic_next_obs) = match &b.critic_obs {
            Some((o, next)) => (o, next),
            None => (&b.obs, &b.next_obs),
        };

        // Critic targets. Reward: r + gamma (1 - done) (min of the twin targets - alpha log pi);
        // cost: c + gamma (1 - done) max of the twin cost targets (pessimistic, no entropy).
        let target = tch::no_grad(|| {
            let (next_a, next_logp, _) = self
                .actors
                .sample_with(&b.next_obs, &standard_normal(n, batch));
            let qt = self.q_all(&self.critics_target, critic_next_obs, &next_a, false);
            let soft_q = qt.select(1, 0).minimum(&qt.select(1, 1)) - &alpha * next_logp;
            let reward_y: Tensor = &b.rewards + (1.0 - &b.dones) * gamma * soft_q;
            let mut ys = vec![reward_y.shallow_clone(), reward_y];
            if let (true, Some(costs)) = (self.has_cost_critics(), &b.costs) {
                let qc = qt.select(1, 2).maximum(&qt.select(1, 3));
                let cost_y: Tensor = costs + (1.0 - &b.dones) * self.cost_gamma * qc;
                ys.push(cost_y.shallow_clone());
                ys.push(cost_y);
            }
            Tensor::stack(&ys, 1)
        });
        let q = self.q_all(&self.critics, critic_obs, &b.actions, false);
        // Per agent and critic: MSE over the minibatch; summed over critics and agents (each
        // agent's gradient is its own, as if it were updated alone).
        let mse = (&q - &target)
            .square()
            .mean_dim([2i64, 3].as_slice(), false, Kind::Float);
        let q_loss = mse.sum(Kind::Float);
        self.critic_opt.backward_step(&q_loss);
        let mut losses = Losses {
            q_loss: mse.narrow(1, 0, 2).mean(Kind::Float).double_value(&[]),
            actor_loss: 0.0,
            alpha: self.alpha(0),
            cost_q: 0.0,
        };
        if self.has_cost_critics() {
            let qc = q.narrow(1, 2, 2).mean(Kind::Float).double_value(&[]);
            losses.cost_q = qc * (1.0 - self.cost_gamma);
        }

        // Delayed policy update, `policy_frequency` times to compensate.
        let every = self.cfg.policy_frequency.max(1) as i64;
        if self.updates % every == 0 {
            for _ in 0..every {
                let (pi, logp, _) = self.actors.sample_with(&b.obs, &standard_normal(n, batch));
                let q_pi = self.q_all(&self.critics, critic_obs, &pi, true);
                let q_reward = q_pi.select(1, 0).minimum(&q_pi.select(1, 1));
                let alpha = self.log_alpha.exp().detach();
                // Penalty method: alpha log pi - Q_r. Lagrangian (SAC-Lag):
                // (alpha log pi - Q_r + lambda Q_c) / (1 + lambda).
                let per_sample = if self.has_cost_critics() {
                    let q_cost = q_pi.select(1, 2).maximum(&q_pi.select(1, 3));
                    (&alpha * &logp - q_reward + q_cost * lambda) / (1.0 + lambda)
                } else {
                    &alpha * &logp - q_reward
                };
                let per_agent = per_sample.mean_dim([1i64, 2].as_slice(), false, Kind::Float);
                self.actor_opt.backward_step(&per_agent.sum(Kind::Float));
                losses.actor_loss = per_agent.mean(Kind::Float).double_value(&[]);
                if let Some(opt) = self.alpha_opt.as_mut() {
                    let logp = tch::no_grad(|| {
                        self.actors
                            .sample_with(&b.obs, &standard_normal(n, batch))
                            .1
                    });
                    let alpha_loss = (-self.log_alpha.exp() * (logp + self.target_entropy))
                        .mean_dim([1i64, 2].as_slice(), false, Kind::Float)
                        .sum(Kind::Float);
                    opt.backward_step(&alpha_loss);
                }
            }
            losses.alpha = self.alpha(0);
        }

        // Polyak-averaged targets: target <- tau source + (1 - tau) target.
        if self.updates % self.cfg.target_network_frequency.max(1) as i64 == 0 {
            let tau = self.cfg.tau;
            tch::no_grad(|| {
                for (t, s) in self
                    .critics_target
                    .layers
                    .iter_mut()
                    .zip(&self.critics.layers)
                {
                    let _ = t.w.lerp_(&s.w, tau);
                    let _ = t.b.lerp_(&s.b, tau);
                }
            });
        }
        self.updates += 1;
        losses
    }

    /// Every tensor of the learners (networks, targets, log alpha, Adam moments), by name.
    pub fn state(&self) -> Vec<(String, Tensor)> {
        let mut out = self.actors.net.named("actor");
        out.extend(self.critics.named("critic"));
        out.extend(self.critics_target.named("target"));
        out.push(("log_alpha".into(), self.log_alpha.shallow_clone()));
        out.extend(self.actor_opt.state());
        out.extend(self.critic_opt.state());
        if let Some(a) = &self.alpha_opt {
            out.extend(a.state());
        }
        out
    }

    /// Adam step counts and the update counter.
    pub fn counters(&self) -> Counters {
        Counters {
            actor_steps: self.actor_opt.t,
            critic_steps: self.critic_opt.t,
            alpha_steps: self.alpha_opt.as_ref().map_or(0, |a| a.t),
            updates: self.updates,
        }
    }

    /// Restore what [`Agents::state`] and [`Agents::counters`] saved.
    pub fn restore(&mut self, saved: &[(String, Tensor)], c: Counters) -> Result<()> {
        let map: std::collections::HashMap<&str, &Tensor> =
            saved.iter().map(|(n, t)| (n.as_str(), t)).collect();
        tch::no_grad(|| {
            for (name, mut t) in self.state() {
                let src = map
                    .get(name.as_str())
                    .ok_or_else(|| Error::MissingTensor(name.clone()))?;
                if src.size() != t.size() {
                    return Err(Error::MissingTensor(format!(
                        "{name} (shape {:?} in the checkpoint, {:?} in the config)",
                        src.size(),
                        t.size()
                    )));
                }
                t.copy_(src);
            }
            Ok::<(), Error>(())
        })?;
        self.actor_opt.t = c.actor_steps;
        self.critic_opt.t = c.critic_steps;
        if let Some(a) = self.alpha_opt.as_mut() {
            a.t = c.alpha_steps;
        }
        self.updates = c.updates;
        Ok(())
    }

    /// Agent `i`'s deterministic actor as plain weight arrays (`[out][in]` row-major, as
    /// the blob stores them): fc1, fc2 and the mean head with tanh.
    pub fn export_layers(&self, i: usize) -> Vec<wakesteer_export::LayerSpec> {
        use wakesteer_export::{Activation, LayerSpec};
        let to_vec = |t: &Tensor| {
            let t = t.contiguous().view([-1]);
            let len = t.size()[0] as usize;
            let mut v = vec![0f32; len];
            t.copy_data(&mut v, len);
            v
        };
        let i = i as i64;
        let layer = |l: &GroupLinear, cols: Option<i64>, act: Activation| {
            let (mut w, mut b) = (l.w.select(0, i), l.b.select(0, i).select(0, 0));
            if let Some(c) = cols {
                w = w.narrow(1, 0, c);
                b = b.narrow(0, 0, c);
            }
            let s = w.size();
            LayerSpec {
                inputs: s[0] as usize,
                outputs: s[1] as usize,
                activation: act,
                weights: to_vec(&w.transpose(0, 1)),
                bias: to_vec(&b),
            }
        };
        let l = &self.actors.net.layers;
        vec![
            layer(&l[0], None, Activation::Relu),
            layer(&l[1], None, Activation::Relu),
            layer(&l[2], Some(1), Activation::Tanh),
        ]
    }
}
