//! Soft Actor-Critic for one agent, after CleanRL's `sac_continuous_action.py`: the whole
//! update reads top to bottom in [`Sac::update`]. I-SAC is one of these per turbine.
//!
//! Actor: obs -> 256 -> 256 (ReLU) -> mean, log-std (tanh-squashed into [-5, 2]); actions
//! tanh(N(mean, std)) in [-1, 1]. Two Q networks (obs, action) -> 256 -> 256 -> 1 with
//! Polyak-averaged targets; entropy coefficient tuned toward target entropy -|A|.

use crate::adam::Adam;
use crate::config::SacConfig;
use crate::error::{Error, Result};
use tch::nn::{self, Module};
use tch::{Kind, Tensor};

pub use crate::replay::{Batch, ReplayBuffer};

const LOG_STD_MIN: f64 = -5.0;
const LOG_STD_MAX: f64 = 2.0;

/// A linear layer initialised as PyTorch's `nn.Linear` (and so CleanRL): weights and bias
/// uniform in +-1/sqrt(fan_in). tch's default weight init is Kaiming-uniform with the ReLU
/// gain, bound sqrt(6/fan_in), about 2.4x larger.
pub fn torch_linear<'a>(
    p: impl std::borrow::Borrow<nn::Path<'a>>,
    inputs: i64,
    outputs: i64,
) -> nn::Linear {
    let bound = 1.0 / (inputs as f64).sqrt();
    let init = nn::Init::Uniform {
        lo: -bound,
        up: bound,
    };
    nn::linear(
        p,
        inputs,
        outputs,
        nn::LinearConfig {
            ws_init: init,
            bs_init: Some(init),
            bias: true,
        },
    )
}

fn mlp(p: nn::Path, inputs: i64, hidden: i64, outputs: i64) -> nn::Sequential {
    nn::seq()
        .add(torch_linear(&p / "fc1", inputs, hidden))
        .add_fn(|x| x.relu())
        .add(torch_linear(&p / "fc2", hidden, hidden))
        .add_fn(|x| x.relu())
        .add(torch_linear(&p / "fc3", hidden, outputs))
}

/// The actor's layers (kept separately so the mean head can be exported).
pub struct Actor {
    /// First hidden layer.
    pub fc1: nn::Linear,
    /// Second hidden layer.
    pub fc2: nn::Linear,
    /// Mean head.
    pub fc_mean: nn::Linear,
    /// Log-std head.
    pub fc_logstd: nn::Linear,
}

impl Actor {
    fn new(p: &nn::Path, obs_dim: i64, hidden: i64) -> Self {
        Actor {
            fc1: torch_linear(p / "fc1", obs_dim, hidden),
            fc2: torch_linear(p / "fc2", hidden, hidden),
            fc_mean: torch_linear(p / "fc_mean", hidden, 1),
            fc_logstd: torch_linear(p / "fc_logstd", hidden, 1),
        }
    }

    fn trunk(&self, obs: &Tensor) -> Tensor {
        self.fc2.forward(&self.fc1.forward(obs).relu()).relu()
    }

    /// (mean, log_std) of the pre-squash Gaussian.
    pub fn dist(&self, obs: &Tensor) -> (Tensor, Tensor) {
        let h = self.trunk(obs);
        let log_std = self.fc_logstd.forward(&h).tanh();
        let log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (log_std + 1.0);
        (self.fc_mean.forward(&h), log_std)
    }

    /// A sampled action, its log-probability, and the deterministic action tanh(mean).
    pub fn sample(&self, obs: &Tensor) -> (Tensor, Tensor, Tensor) {
        let eps = standard_normal(obs.size()[0]);
        self.sample_with(obs, &eps)
    }

    /// [`Actor::sample`] with the standard normal draw `eps` [B, 1] given.
    pub fn sample_with(&self, obs: &Tensor, eps: &Tensor) -> (Tensor, Tensor, Tensor) {
        let (mean, log_std) = self.dist(obs);
        let std = log_std.exp();
        let x = &mean + &std * eps;
        let y = x.tanh();
        let log_prob = -((&x - &mean) / &std).square() * 0.5
            - &log_std
            - 0.5 * (2.0 * std::f64::consts::PI).ln();
        let one_minus: Tensor = y.square().neg() + (1.0 + 1e-6);
        let squash = one_minus.log();
        let log_prob = (log_prob - squash).sum_dim_intlist([1i64].as_slice(), true, Kind::Float);
        (y, log_prob, mean.tanh())
    }
}

/// A [B, 1] standard normal draw from torch's global generator (what `randn_like` of the
/// [B, 1] mean draws).
fn standard_normal(batch: i64) -> Tensor {
    Tensor::randn([batch, 1], (Kind::Float, tch::Device::Cpu))
}

/// The Gaussian draws of one [`Sac::update`], in the order the update uses them. CleanRL
/// draws them inside the update; drawing them first, on the calling thread, leaves torch's
/// global generator untouched while learners update on parallel threads, so the result does
/// not depend on how many threads there are.
pub struct UpdateNoise {
    next_action: Tensor,
    /// Per policy iteration: the actor-loss draw and, with autotune, the alpha-loss draw.
    policy: Vec<(Tensor, Option<Tensor>)>,
}

/// One SAC learner.
pub struct Sac {
    cfg: SacConfig,
    /// Actor parameters.
    pub actor_vs: nn::VarStore,
    /// The actor.
    pub actor: Actor,
    q_vs: nn::VarStore,
    q1: nn::Sequential,
    q2: nn::Sequential,
    target_vs: nn::VarStore,
    q1_target: nn::Sequential,
    q2_target: nn::Sequential,
    log_alpha: Tensor,
    actor_opt: Adam,
    q_opt: Adam,
    alpha_opt: Option<Adam>,
    alpha_vs: nn::VarStore,
    target_entropy: f64,
    updates: usize,
}

/// Losses of one update, for the metrics file.
#[derive(Clone, Copy, Debug, Default)]
pub struct Losses {
    /// Mean of the two critics' MSE.
    pub q_loss: f64,
    /// Actor loss (last policy update).
    pub actor_loss: f64,
    /// Entropy coefficient.
    pub alpha: f64,
}

impl Sac {
    /// A learner for `obs_dim` observations and one action.
    pub fn new(cfg: &SacConfig, obs_dim: i64) -> Result<Self> {
        let dev = tch::Device::Cpu;
        let actor_vs = nn::VarStore::new(dev);
        let actor = Actor::new(&actor_vs.root(), obs_dim, cfg.hidden);
        let q_vs = nn::VarStore::new(dev);
        let q1 = mlp(q_vs.root() / "q1", obs_dim + 1, cfg.hidden, 1);
        let q2 = mlp(q_vs.root() / "q2", obs_dim + 1, cfg.hidden, 1);
        let mut target_vs = nn::VarStore::new(dev);
        let q1_target = mlp(target_vs.root() / "q1", obs_dim + 1, cfg.hidden, 1);
        let q2_target = mlp(target_vs.root() / "q2", obs_dim + 1, cfg.hidden, 1);
        target_vs.copy(&q_vs)?;
        let alpha_vs = nn::VarStore::new(dev);
        // CleanRL: a tuned coefficient starts at alpha = 1 (log_alpha = 0); a fixed one is
        // `alpha`.
        let alpha0 = if cfg.autotune {
            cfg.alpha_init
        } else {
            cfg.alpha
        };
        let log_alpha = alpha_vs
            .root()
            .var("log_alpha", &[1], nn::Init::Const(alpha0.ln()));
        let actor_opt = Adam::new(&actor_vs, "actor", cfg.policy_lr);
        let q_opt = Adam::new(&q_vs, "q", cfg.q_lr);
        let alpha_opt = if cfg.autotune {
            Some(Adam::new(&alpha_vs, "alpha", cfg.alpha_lr))
        } else {
            None
        };
        Ok(Sac {
            cfg: cfg.clone(),
            actor_vs,
            actor,
            q_vs,
            q1,
            q2,
            target_vs,
            q1_target,
            q2_target,
            log_alpha,
            actor_opt,
            q_opt,
            alpha_opt,
            alpha_vs,
            target_entropy: -1.0,
            updates: 0,
        })
    }

    fn q(net: &nn::Sequential, obs: &Tensor, act: &Tensor) -> Tensor {
        net.forward(&Tensor::cat(&[obs, act], 1))
    }

    /// Current entropy coefficient.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp().double_value(&[0])
    }

    /// Stochastic actions for a batch of observations [N, 6] -> [N] in [-1, 1].
    pub fn act(&self, obs: &Tensor) -> Vec<f32> {
        let a = tch::no_grad(|| self.actor.sample(obs).0);
        let a = a.view([-1]);
        let n = a.size()[0] as usize;
        let mut v = vec![0f32; n];
        a.copy_data(&mut v, n);
        v
    }

    /// One gradient step of the critics, and of actor and alpha every `policy_frequency`.
    pub fn update(&mut self, b: &Batch) -> Losses {
        let noise = self.draw_update_noise(b.obs.size()[0]);
        self.update_with_noise(b, noise)
    }

    /// Draw, from torch's global generator, the noise the next update of a `batch`-row
    /// minibatch uses (see [`UpdateNoise`]).
    pub fn draw_update_noise(&self, batch: i64) -> UpdateNoise {
        let next_action = standard_normal(batch);
        let mut policy = Vec::new();
        if self.updates % self.cfg.policy_frequency.max(1) == 0 {
            for _ in 0..self.cfg.policy_frequency.max(1) {
                let actor = standard_normal(batch);
                let alpha = self.alpha_opt.as_ref().map(|_| standard_normal(batch));
                policy.push((actor, alpha));
            }
        }
        UpdateNoise {
            next_action,
            policy,
        }
    }

    /// [`Sac::update`] with its noise drawn beforehand by [`Sac::draw_update_noise`]; touches
    /// no global random state, so learners may update on parallel threads.
    pub fn update_with_noise(&mut self, b: &Batch, noise: UpdateNoise) -> Losses {
        let alpha = self.log_alpha.exp().detach();
        // Critic target: r + gamma (1 - done) (min Q_target(s', a') - alpha log pi(a'|s')).
        let next_q = tch::no_grad(|| {
            let (next_a, next_logp, _) = self.actor.sample_with(&b.next_obs, &noise.next_action);
            let q1t = Self::q(&self.q1_target, &b.next_obs, &next_a);
            let q2t = Self::q(&self.q2_target, &b.next_obs, &next_a);
            let min_q = q1t.minimum(&q2t) - &alpha * next_logp;
            &b.rewards + (1.0 - &b.dones) * self.cfg.gamma * min_q
        });
        let q1 = Self::q(&self.q1, &b.obs, &b.actions);
        let q2 = Self::q(&self.q2, &b.obs, &b.actions);
        let q_loss =
            (&q1 - &next_q).square().mean(Kind::Float) + (&q2 - &next_q).square().mean(Kind::Float);
        self.q_opt.backward_step(&q_loss);
        let mut losses = Losses {
            q_loss: q_loss.double_value(&[]) / 2.0,
            actor_loss: 0.0,
            alpha: self.alpha(),
        };

        // Delayed policy update, `policy_frequency` times to compensate (CleanRL, TD3 style).
        if !noise.policy.is_empty() {
            for (actor_eps, alpha_eps) in &noise.policy {
                let (pi, logp, _) = self.actor.sample_with(&b.obs, actor_eps);
                let min_q = Self::q(&self.q1, &b.obs, &pi).minimum(&Self::q(&self.q2, &b.obs, &pi));
                let alpha = self.log_alpha.exp().detach();
                let actor_loss = (&alpha * &logp - min_q).mean(Kind::Float);
                self.actor_opt.backward_step(&actor_loss);
                self.q_opt.zero_grad(); // the actor loss also reached the critics' gradients
                losses.actor_loss = actor_loss.double_value(&[]);
                if let (Some(opt), Some(eps)) = (self.alpha_opt.as_mut(), alpha_eps) {
                    let logp = tch::no_grad(|| self.actor.sample_with(&b.obs, eps).1);
                    let alpha_loss =
                        (-self.log_alpha.exp() * (logp + self.target_entropy)).mean(Kind::Float);
                    opt.backward_step(&alpha_loss);
                }
            }
            losses.alpha = self.alpha();
        }
        // Polyak-averaged targets.
        if self.updates % self.cfg.target_network_frequency.max(1) == 0 {
            let tau = self.cfg.tau;
            tch::no_grad(|| {
                let src = self.q_vs.variables();
                for (name, mut t) in self.target_vs.variables() {
                    let s = &src[&name];
                    t.copy_(&(s * tau + &t * (1.0 - tau)));
                }
            });
        }
        self.updates += 1;
        let _ = &self.alpha_vs;
        losses
    }

    /// Every tensor of the learner (networks, targets, log alpha, Adam moments), by name.
    pub fn state(&self) -> Vec<(String, Tensor)> {
        let mut out = Vec::new();
        for (prefix, vs) in [
            ("actor", &self.actor_vs),
            ("q", &self.q_vs),
            ("target", &self.target_vs),
            ("alpha", &self.alpha_vs),
        ] {
            let mut named: Vec<(String, Tensor)> = vs.variables().into_iter().collect();
            named.sort_by(|a, b| a.0.cmp(&b.0));
            out.extend(named.into_iter().map(|(n, t)| (format!("{prefix}.{n}"), t)));
        }
        out.extend(self.actor_opt.state());
        out.extend(self.q_opt.state());
        if let Some(a) = &self.alpha_opt {
            out.extend(a.state());
        }
        out
    }

    /// Adam step counts and the update counter.
    pub fn counters(&self) -> [i64; 4] {
        [
            self.actor_opt.t,
            self.q_opt.t,
            self.alpha_opt.as_ref().map_or(0, |a| a.t),
            self.updates as i64,
        ]
    }

    /// Restore what [`Sac::state`] and [`Sac::counters`] saved.
    pub fn restore(&mut self, saved: &[(String, Tensor)], counters: [i64; 4]) -> Result<()> {
        let map: std::collections::HashMap<&str, &Tensor> =
            saved.iter().map(|(n, t)| (n.as_str(), t)).collect();
        let state = self.state();
        tch::no_grad(|| {
            for (name, mut t) in state {
                let src = map
                    .get(name.as_str())
                    .ok_or_else(|| Error::MissingTensor(name.clone()))?;
                t.copy_(src);
            }
            Ok::<(), Error>(())
        })?;
        self.actor_opt.t = counters[0];
        self.q_opt.t = counters[1];
        if let Some(a) = self.alpha_opt.as_mut() {
            a.t = counters[2];
        }
        self.updates = counters[3] as usize;
        Ok(())
    }

    /// The deterministic actor as plain weight arrays (fc1, fc2, mean head with tanh).
    pub fn export_layers(&self) -> Vec<wakesteer_export::LayerSpec> {
        use wakesteer_export::{Activation, LayerSpec};
        let to_vec = |t: &Tensor| {
            let t = t.contiguous().view([-1]);
            let n = t.size()[0] as usize;
            let mut v = vec![0f32; n];
            t.copy_data(&mut v, n);
            v
        };
        let layer = |l: &nn::Linear, act: Activation| {
            let s = l.ws.size();
            LayerSpec {
                inputs: s[1] as usize,
                outputs: s[0] as usize,
                activation: act,
                weights: to_vec(&l.ws),
                bias: to_vec(l.bs.as_ref().expect("bias")),
            }
        };
        vec![
            layer(&self.actor.fc1, Activation::Relu),
            layer(&self.actor.fc2, Activation::Relu),
            layer(&self.actor.fc_mean, Activation::Tanh),
        ]
    }
}
