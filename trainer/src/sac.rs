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
use crate::group_mlp::{flatten, GroupLinear, GroupMlp, Trace};
use tch::{Kind, Tensor};

pub use crate::replay::{Batch, ReplayBuffer};

const LOG_STD_MIN: f64 = -5.0;
const LOG_STD_MAX: f64 = 2.0;
/// Action dimension of one agent (its turbine's yaw).
pub const ACTION_DIM: i64 = 1;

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
    /// The actors' raw outputs `[N, B, 2]` (mean, pre-squash log-std) for `obs [N, B, obs]`
    /// and the trace of the pass.
    fn forward(&self, obs: &Tensor) -> (Tensor, Trace) {
        match &self.input_mask {
            Some(mask) => self.net.run_traced(&(obs * mask)),
            None => self.net.run_traced(obs),
        }
    }

    /// (mean, log_std) of the pre-squash Gaussian, each `[N, B, 1]`, for `obs [N, B, obs]`,
    /// and `tanh` of the raw log-std output (its derivative is `1 - t^2`).
    fn dist_of(out: &Tensor) -> (Tensor, Tensor, Tensor) {
        let mean = out.narrow(2, 0, 1);
        let t = out.narrow(2, 1, 1).tanh();
        let log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (&t + 1.0);
        (mean, log_std, t)
    }

    /// (mean, log_std) of the pre-squash Gaussian, each `[N, B, 1]`, for `obs [N, B, obs]`.
    pub fn dist(&self, obs: &Tensor) -> (Tensor, Tensor) {
        let (mean, log_std, _) = Self::dist_of(&self.forward(obs).0);
        (mean, log_std)
    }

    /// A sampled action, its log-probability and the deterministic action tanh(mean), each
    /// `[N, B, 1]`, with the standard normal draw `eps [N, B, 1]` given.
    pub fn sample_with(&self, obs: &Tensor, eps: &Tensor) -> (Tensor, Tensor, Tensor) {
        let (mean, log_std) = self.dist(obs);
        let s = Squashed::new(&mean, &log_std, eps);
        (s.y, s.log_prob, mean.tanh())
    }

    /// [`Actors::sample_with`] with the draw from torch's global generator.
    pub fn sample(&self, obs: &Tensor) -> (Tensor, Tensor, Tensor) {
        let s = obs.size();
        self.sample_with(obs, &standard_normal(s[0], s[1]))
    }
}

/// A tanh-squashed Gaussian draw `y = tanh(x)`, `x = mean + std eps`, with what its
/// log-probability's gradient needs.
struct Squashed {
    std: Tensor,
    /// `(x - mean) / std`.
    u: Tensor,
    y: Tensor,
    /// log N(x; mean, std) - log(1 - tanh(x)^2 + 1e-6), the tanh change of variables.
    log_prob: Tensor,
}

impl Squashed {
    fn new(mean: &Tensor, log_std: &Tensor, eps: &Tensor) -> Self {
        let std = log_std.exp();
        let x = mean + &std * eps;
        let y = x.tanh();
        let u = (&x - mean) / &std;
        let log_prob = -u.square() * 0.5 - log_std - 0.5 * (2.0 * std::f64::consts::PI).ln();
        let squash = (y.square().neg() + (1.0 + 1e-6)).log();
        let log_prob = (log_prob - squash).sum_dim_intlist([2i64].as_slice(), true, Kind::Float);
        Squashed {
            std,
            u,
            y,
            log_prob,
        }
    }

    /// The gradients at the actor's raw outputs `[N, B, 2]` (mean, pre-squash log-std),
    /// given the loss's gradients at the action (`d_y`) and at the log-probability
    /// (`d_logp`), `eps` the draw and `t` the tanh of the raw log-std: the chain rule
    /// through `x = mean + std eps`, `y = tanh(x)` and `log_prob`, as autograd takes it.
    fn raw_output_grads(&self, d_y: &Tensor, d_logp: &Tensor, eps: &Tensor, t: &Tensor) -> Tensor {
        let (std, u, y) = (&self.std, &self.u, &self.y);
        let one_minus_y2 = y.square().neg() + 1.0;
        // d log_prob / d y through -log(1 - y^2 + 1e-6).
        let d_y = d_y + d_logp * (y * 2.0 / (&one_minus_y2 + 1e-6));
        // d / d x: through y = tanh(x), and through -u^2 / 2 with u = (x - mean) / std.
        let d_x = d_y * &one_minus_y2 + d_logp * (-(u / std));
        let d_mean = &d_x + d_logp * (u / std);
        let d_std = &d_x * eps + d_logp * (u.square() / std);
        // log_std enters through std = exp(log_std) and the -log_std term.
        let d_log_std = d_std * std - d_logp;
        let d_raw = d_log_std * (0.5 * (LOG_STD_MAX - LOG_STD_MIN)) * (t.square().neg() + 1.0);
        Tensor::cat(&[d_mean, d_raw], 2)
    }
}

/// `d min(a, b) / d a` (`smaller`) or `d max(a, b) / d a`: 1 where `a` is chosen, 0.5 on a
/// tie, 0 elsewhere (torch.minimum / maximum's backward).
fn pick(a: &Tensor, b: &Tensor, smaller: bool) -> Tensor {
    let chosen = if smaller {
        a.lt_tensor(b)
    } else {
        a.gt_tensor(b)
    };
    chosen.to_kind(Kind::Float) + a.eq_tensor(b).to_kind(Kind::Float) * 0.5
}

/// The gradient at `log_alpha [N, 1, 1]` of CleanRL's entropy-coefficient loss, `-alpha (log
/// pi + target entropy)` averaged over the batch and summed over agents, for `logp [N, B,
/// 1]`: `-alpha mean_b(log pi + target entropy)`, with autograd's operations in autograd's
/// order (the mean's backward `1 / B`, the product's summed over the batch, the negation,
/// the exponential's), so the same bits without building its graph
/// (`the_entropy_gradient_is_autograds`).
fn alpha_loss_grad(log_alpha: &Tensor, logp: &Tensor, target_entropy: f64) -> Tensor {
    let batch = logp.size()[1];
    let per_sample = (logp + target_entropy) * (1.0 / batch as f64);
    -per_sample.sum_dim_intlist([1i64].as_slice(), true, Kind::Float) * log_alpha.exp()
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
    /// [N, K, B, 1]`, each agent's input repeated for its K critics, and the pass's trace.
    fn q_all(&self, net: &GroupMlp, obs: &Tensor, act: &Tensor) -> (Tensor, Trace) {
        let (n, k) = (self.n, self.critics_per_agent);
        let b = obs.size()[1];
        let x = Tensor::cat(&[obs, act], 2)
            .unsqueeze(1)
            .expand([n, k, b, self.critic_obs_dim + ACTION_DIM], false)
            .reshape([n * k, b, self.critic_obs_dim + ACTION_DIM]);
        let (q, trace) = net.run_traced(&x);
        (q.view([n, k, b, 1]), trace)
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

    /// The actor loss's gradients at every actor parameter (in [`GroupMlp::named`]'s
    /// order) and the loss, averaged over agents, for the draw `eps [N, B, 1]`.
    ///
    /// Penalty method: alpha log pi - Q_r. Lagrangian (SAC-Lag): (alpha log pi - Q_r +
    /// lambda Q_c) / (1 + lambda). Averaged over the batch, summed over agents.
    fn actor_grads(
        &self,
        obs: &Tensor,
        critic_obs: &Tensor,
        eps: &Tensor,
        alpha: &Tensor,
        lambda: f64,
    ) -> (Vec<Tensor>, f64) {
        let (n, k, batch) = (self.n, self.critics_per_agent, obs.size()[1]);
        let (out, actor_trace) = self.actors.forward(obs);
        let (mean, log_std, t) = Actors::dist_of(&out);
        let pi = Squashed::new(&mean, &log_std, eps);
        let (q_pi, critic_trace) = self.q_all(&self.critics, critic_obs, &pi.y);
        let q_reward = q_pi.select(1, 0).minimum(&q_pi.select(1, 1));
        let (per_sample, scale) = if self.has_cost_critics() {
            let q_cost = q_pi.select(1, 2).maximum(&q_pi.select(1, 3));
            (
                (alpha * &pi.log_prob - &q_reward + &q_cost * lambda) / (1.0 + lambda),
                1.0 / (batch as f64 * (1.0 + lambda)),
            )
        } else {
            (alpha * &pi.log_prob - &q_reward, 1.0 / batch as f64)
        };
        let per_agent = per_sample.mean_dim([1i64, 2].as_slice(), false, Kind::Float);
        let loss = per_agent.mean(Kind::Float).double_value(&[]);
        // The loss's gradient at each critic's value: -scale at the smaller reward critic,
        // +lambda scale at the larger cost critic (half each on a tie, as torch.minimum /
        // maximum's backward), 0 at the other.
        let q = |c: i64| q_pi.select(1, c);
        let mut d_q = vec![
            pick(&q(0), &q(1), true) * -scale,
            pick(&q(1), &q(0), true) * -scale,
        ];
        if self.has_cost_critics() {
            d_q.push(pick(&q(2), &q(3), false) * (lambda * scale));
            d_q.push(pick(&q(3), &q(2), false) * (lambda * scale));
        }
        let d_q = Tensor::stack(&d_q, 1).view([n * k, batch, 1]);
        // dQ/da through the critics (their weights held), summed over an agent's critics:
        // the action is each critic's last input.
        let action_column = Some(self.critic_obs_dim as usize);
        let d_action = self
            .critics
            .backward(&critic_trace, &d_q, false, action_column)
            .input_column
            .expect("asked for")
            .view([n, k, batch, 1])
            .sum_dim_intlist([1i64].as_slice(), false, Kind::Float);
        let d_logp = alpha * scale;
        let d_out = pi.raw_output_grads(&d_action, &d_logp, eps, &t);
        let grads = self.actors.net.backward(&actor_trace, &d_out, true, None);
        (flatten(grads.params), loss)
    }

    /// One gradient step of every agent's critics, and of actor and alpha every
    /// `policy_frequency`-th call (then `policy_frequency` times, CleanRL / TD3 style).
    /// `lambda` is the Lagrange multiplier on the cost critic (ignored without one). The
    /// Gaussian draws come from torch's global generator, in the order used below.
    ///
    /// The losses are CleanRL's; their gradients are taken by hand (`d_*` below, the chain
    /// rule as autograd would take it) and back-propagated by [`GroupMlp::backward`], which
    /// is faster than autograd here and gives the same gradients (its tests, and
    /// `the_written_out_gradients_are_autograds` in this file).
    pub fn update(&mut self, b: &Batch, lambda: f64) -> Losses {
        let (n, k, batch) = (self.n, self.critics_per_agent, b.obs.size()[1]);
        let gamma = self.cfg.gamma;
        let alpha = self.log_alpha.exp().detach();
        // What the critics read: the observations, or those with the cost appended.
        let (critic_obs, critic_next_obs) = match &b.critic_obs {
            Some((o, next)) => (o, next),
            None => (&b.obs, &b.next_obs),
        };

        // Critic targets. Reward: r + gamma (1 - done) (min of the twin targets - alpha log pi);
        // cost: c + gamma (1 - done) max of the twin cost targets (pessimistic, no entropy).
        let target = {
            let (next_a, next_logp, _) = self
                .actors
                .sample_with(&b.next_obs, &standard_normal(n, batch));
            let (qt, _) = self.q_all(&self.critics_target, critic_next_obs, &next_a);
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
        };
        let (q, trace) = self.q_all(&self.critics, critic_obs, &b.actions);
        // Per agent and critic: MSE over the minibatch; summed over critics and agents (each
        // agent's gradient is its own, as if it were updated alone). Its gradient at q:
        // 2 (q - y) / B.
        let error = &q - &target;
        let mse = error
            .square()
            .mean_dim([2i64, 3].as_slice(), false, Kind::Float);
        let d_q = (error * (2.0 / batch as f64)).view([n * k, batch, 1]);
        let grads = self.critics.backward(&trace, &d_q, true, None);
        // Polyak-averaged targets, target <- tau source + (1 - tau) target, in the critic
        // optimiser's pass (the actor and entropy steps below do not read them).
        let mut targets = Vec::new();
        if self.updates % self.cfg.target_network_frequency.max(1) as i64 == 0 {
            for l in &self.critics_target.layers {
                targets.push(l.w.shallow_clone());
                targets.push(l.b.shallow_clone());
            }
        }
        self.critic_opt
            .step_averaging(flatten(grads.params), &mut targets, self.cfg.tau);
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
                let eps = standard_normal(n, batch);
                let alpha = self.log_alpha.exp().detach();
                let (grads, actor_loss) =
                    self.actor_grads(&b.obs, critic_obs, &eps, &alpha, lambda);
                losses.actor_loss = actor_loss;
                self.actor_opt.step(grads);
                if let Some(opt) = self.alpha_opt.as_mut() {
                    let logp = self
                        .actors
                        .sample_with(&b.obs, &standard_normal(n, batch))
                        .1;
                    opt.step(vec![alpha_loss_grad(
                        &self.log_alpha,
                        &logp,
                        self.target_entropy,
                    )]);
                }
            }
            losses.alpha = self.alpha(0);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// [`alpha_loss_grad`] gives autograd's gradient of the entropy loss bit for bit.
    #[test]
    fn the_entropy_gradient_is_autograds() {
        for (n, batch) in [(3i64, 256i64), (2, 100), (1, 7)] {
            tch::manual_seed(5);
            let f = (Kind::Float, tch::Device::Cpu);
            let log_alpha = (Tensor::randn([n, 1, 1], f) * 0.5).set_requires_grad(true);
            let logp = Tensor::randn([n, batch, 1], f) * 2.0;
            let loss = (-log_alpha.exp() * (&logp + -1.0))
                .mean_dim([1i64, 2].as_slice(), false, Kind::Float)
                .sum(Kind::Float);
            let reference = Tensor::run_backward(&[loss], &[&log_alpha], false, false);
            let ours = tch::no_grad(|| alpha_loss_grad(&log_alpha, &logp, -1.0));
            let bits = |t: &Tensor| {
                let mut v = vec![0f32; t.numel()];
                let len = v.len();
                t.contiguous().view([-1]).copy_data(&mut v, len);
                v.into_iter().map(f32::to_bits).collect::<Vec<_>>()
            };
            assert_eq!(bits(&ours), bits(&reference[0]), "N {n}, B {batch}");
        }
    }

    /// The actor loss's gradients taken by hand ([`Agents::actor_grads`]) against autograd's
    /// of the same loss written with libtorch's operators (CleanRL's actor loss), with and
    /// without the cost critics, with and without an input mask.
    #[test]
    fn the_written_out_gradients_are_autograds() {
        for (cost, masked) in [(false, false), (true, false), (true, true)] {
            tch::manual_seed(11);
            let cfg = SacConfig {
                hidden: 32,
                ..SacConfig::default()
            };
            let (n, obs_dim, batch) = (2i64, 6i64, 16i64);
            let mut agents = Agents::new(&cfg, n as usize, obs_dim, cost).unwrap();
            if masked {
                agents.ignore_actor_inputs(&[4]).unwrap();
            }
            let f = (Kind::Float, tch::Device::Cpu);
            let obs = Tensor::randn([n, batch, obs_dim], f);
            let eps = Tensor::randn([n, batch, 1], f);
            let alpha = Tensor::full([n, 1, 1], 0.3, f);
            let lambda = if cost { 0.7 } else { 0.0 };
            let params: Vec<Tensor> = agents
                .actors
                .net
                .named("a")
                .into_iter()
                .map(|(_, t)| t)
                .collect();

            let input = match &agents.actors.input_mask {
                Some(m) => &obs * m,
                None => obs.shallow_clone(),
            };
            let (mean, log_std, _) = Actors::dist_of(&agents.actors.net.run_autograd(&input));
            let pi = Squashed::new(&mean, &log_std, &eps);
            let k = agents.critics_per_agent;
            let x = Tensor::cat(&[&obs, &pi.y], 2)
                .unsqueeze(1)
                .expand([n, k, batch, obs_dim + 1], false)
                .reshape([n * k, batch, obs_dim + 1]);
            let q = agents.critics.run_autograd(&x).view([n, k, batch, 1]);
            let q_reward = q.select(1, 0).minimum(&q.select(1, 1));
            let per_sample = if cost {
                let q_cost = q.select(1, 2).maximum(&q.select(1, 3));
                (&alpha * &pi.log_prob - q_reward + q_cost * lambda) / (1.0 + lambda)
            } else {
                &alpha * &pi.log_prob - q_reward
            };
            let per_agent = per_sample.mean_dim([1i64, 2].as_slice(), false, Kind::Float);
            let reference =
                Tensor::run_backward(&[per_agent.sum(Kind::Float)], &params, false, false);
            let reference_loss = per_agent.mean(Kind::Float).double_value(&[]);

            let (grads, loss) = agents.actor_grads(&obs, &obs, &eps, &alpha, lambda);
            assert!((loss - reference_loss).abs() <= 1e-6 * reference_loss.abs().max(1.0));
            for (i, (m, r)) in grads.iter().zip(&reference).enumerate() {
                let err = (m - r).abs().max().double_value(&[]);
                let size = r.abs().max().double_value(&[]);
                assert!(
                    err <= 1e-4 * size.max(1e-3),
                    "cost {cost}, masked {masked}, parameter {i}: {err:e} at size {size:e}"
                );
            }
            if masked {
                let w = &grads[0];
                assert_eq!(w.narrow(1, 4, 1).abs().max().double_value(&[]), 0.0);
            }
        }
    }
}
