//! `[sac]`, `[train]` and `[lagrangian]`: the trainer's sections of the run file (read by
//! `wakesteer-trainer`; parsed and checked here with the rest of the file).

use super::{is_default, is_one, is_zero, is_zero_usize};
use serde::{Deserialize, Serialize};

/// SAC hyper-parameters (CleanRL `sac_continuous_action` defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Hidden width of actor and critics.
    pub hidden: i64,
    /// Discount.
    pub gamma: f64,
    /// Target smoothing.
    pub tau: f64,
    /// Minibatch.
    pub batch_size: usize,
    /// Replay buffer capacity (transitions per agent).
    pub buffer_size: usize,
    /// Environment steps (summed over environments) before learning starts.
    pub learning_starts: usize,
    /// Actor learning rate.
    pub policy_lr: f64,
    /// Critic learning rate.
    pub q_lr: f64,
    /// Entropy-coefficient learning rate.
    pub alpha_lr: f64,
    /// Actor updated every this many critic updates (and then this many times).
    pub policy_frequency: usize,
    /// Target networks updated every this many critic updates.
    pub target_network_frequency: usize,
    /// Tune the entropy coefficient toward target -|A|.
    pub autotune: bool,
    /// Entropy coefficient when not tuned (CleanRL 0.2).
    pub alpha: f64,
    /// Start value of the tuned entropy coefficient (CleanRL: 1, i.e. log alpha = 0).
    pub alpha_init: f64,
}

impl Default for SacConfig {
    fn default() -> Self {
        SacConfig {
            hidden: 256,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 1_000_000,
            learning_starts: 5000,
            policy_lr: 3e-4,
            q_lr: 1e-3,
            alpha_lr: 1e-3,
            policy_frequency: 2,
            target_network_frequency: 1,
            autotune: true,
            alpha: 0.2,
            alpha_init: 1.0,
        }
    }
}

/// Run length and bookkeeping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Cumulative environment steps (summed over the parallel environments).
    pub total_steps: usize,
    /// Seed.
    pub seed: u64,
    /// Intra-op threads of libtorch (the batched updates' matrix products). A speed setting
    /// only: 1 and 2 give the same bits (`trainer/tests/sac.rs`).
    pub torch_threads: i32,
    /// Worker threads for stepping the environments and for the agents' updates (one
    /// learner per thread at a time). The result does not depend on it: environments are
    /// independent, and each update's noise is drawn on the main thread first.
    pub threads: usize,
    /// Gradient steps (per agent) per vector-environment step, as in CleanRL's vectorised
    /// loop: with 15 environments, one update per 15 environment steps by default.
    pub updates_per_step: usize,
    /// Write a checkpoint every this many episodes (reset intervals).
    pub checkpoint_every_episodes: usize,
    /// How the load limit enters learning: `"penalty"` (the paper's shaped reward) or
    /// `"lagrangian"` (reward = power gain, a cost critic and a multiplier, `[lagrangian]`).
    #[serde(skip_serializing_if = "is_default")]
    pub constraint: ConstraintMethod,
    /// Weight of the paper's penalty in the shaped reward (`"penalty"` only): 1 is the paper;
    /// 0.01 puts the penalty (percent points) in the power reward's units (a fraction).
    #[serde(skip_serializing_if = "is_one")]
    pub penalty_scale: f64,
    /// Yaw-activity term: each agent's reward loses this times its turbine's yaw travel in
    /// the control interval, in units of the full rate step (`yaw_rate_deg_s x
    /// control_interval_s`). 0: none (the paper).
    #[serde(skip_serializing_if = "is_zero")]
    pub yaw_travel_cost: f64,
    /// Warm start (setpoint actions only): the actors start out commanding these yaw
    /// offsets, deg, one per turbine, for any observation (e.g. a best static setting
    /// under the load limit); empty: the usual start near 0.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warm_start_yaw_deg: Vec<f64>,
    /// Warm start from a static-yaw search on training boxes (setpoint actions only): the
    /// first this many boxes of the training pool are searched (rainflow Delta, the same
    /// grid and protocol as the study's reference, 5 then 1 deg, the last turbine at 0) and
    /// the actors start at the setting with the best mean gain whose mean Delta is at most
    /// `warm_start_static_margin x Delta_max` (unconstrained: the best). The evaluation box
    /// stays unseen. 0 (the default): no search. The setting found is written to
    /// `<run>/warm_start.csv`.
    #[serde(skip_serializing_if = "is_zero_usize")]
    pub warm_start_static_boxes: usize,
    /// With `warm_start_static_boxes`: the fraction of Delta_max the searched setting may
    /// use (a margin against the spread of Delta between boxes).
    #[serde(skip_serializing_if = "is_point_nine")]
    pub warm_start_static_margin: f64,
    /// With `warm_start_static_boxes`: the search's coarse and fine grid steps, deg (the
    /// study's reference search: 5 then 1).
    #[serde(skip_serializing_if = "is_five_one")]
    pub warm_start_static_grid_deg: [f64; 2],
    /// Step the environments on their own thread while the agents update (`trainer/src/
    /// train.rs`): each vector step's updates then sample the buffer as it was before that
    /// step's transitions were stored (one vector step, 15 of up to 150,000 transitions,
    /// later than in CleanRL's loop), and their multiplier is the previous step's. The order
    /// of data and random draws stays fixed, so the result is still the same for any thread
    /// count, but it is not the bits of the sequential loop (false, the default; the paper).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub overlap_updates: bool,
    /// Whether the actors read their turbine's yaw (observation features 5 and 6: the yaw
    /// offset and its sliding mean). false: those inputs are masked out of every actor
    /// forward pass and their first-layer weights are zero from the start (so they stay
    /// zero, and the exported blob ignores whatever yaw the turbine reports): the policy's
    /// target is a function of the wind alone, as a wake-steering lookup table is, with no
    /// feedback loop through its own yaw (the limit cycle of `reports/pilots/README.md`).
    /// The critics still read the yaw. true (the default): the paper's actors.
    #[serde(skip_serializing_if = "crate::config::is_true")]
    pub actor_observes_yaw: bool,
}

fn is_five_one(v: &[f64; 2]) -> bool {
    *v == [5.0, 1.0]
}

/// The constraint method (`[train] constraint`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintMethod {
    /// The paper's shaped reward: r_power + penalty_scale x min(0, Delta_max - Delta), floored.
    #[default]
    Penalty,
    /// SAC-Lagrangian: reward r_power, cost Delta / Delta_max, twin cost critics, one shared
    /// PID multiplier (`lagrangian.rs`).
    Lagrangian,
}

/// The Lagrangian method's multiplier (`[lagrangian]`; `lagrangian.rs` has the rule).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LagrangianConfig {
    /// Target of the smoothed cost Delta / Delta_max: a margin below the limit (1) against
    /// the estimator's noise and the spread between boxes.
    pub cost_target: f64,
    /// Proportional gain (per unit of cost error).
    pub kp: f64,
    /// Integral gain (per unit of cost error and vector step).
    pub ki: f64,
    /// Integral gain while the smoothed cost is below `cost_target` (0: `ki`). With the
    /// excess cost the error below target is at most `cost_target` (e.g. 0.02) while above
    /// it is ten times that, so one gain lets lambda rise in tens of steps and fall in
    /// tens of thousands: the learner stays far inside the limit
    /// (`reports/pilots/README.md`). A larger gain here lets lambda fall back at a rate of
    /// its own without letting it wind up.
    #[serde(skip_serializing_if = "is_zero")]
    pub ki_below_target: f64,
    /// Derivative gain (on rises of the smoothed cost only).
    pub kd: f64,
    /// Starting multiplier.
    pub lambda_init: f64,
    /// Upper clamp of the multiplier (and of its integral).
    pub lambda_max: f64,
    /// Exponential-average factor of the measured cost per vector step (0: no smoothing).
    pub cost_ema: f64,
    /// Environment steps before the multiplier starts to move (default: `sac.learning_starts`
    /// when 0).
    pub warmup_steps: usize,
    /// Discount of the cost critics (0: `sac.gamma`). Delta is already a 10-minute window,
    /// and a critic's estimate grows by about one step's cost per 1/tau updates through its
    /// Polyak target, so with gamma 0.99 (horizon 100) the paper's 10,000 updates leave it at
    /// a third of its value (`reports/pilots/lagrangian-d20`); 0.95 (horizon 20) converges
    /// within the run.
    pub cost_gamma: f64,
    /// Environments (the first `probe_envs` of `env.n_env`) that act with the deterministic
    /// policy, tanh(mean), the one that is exported and runs on the turbine; when > 0 the
    /// multiplier takes their cost instead of the pool's. 0 (the default): every environment
    /// explores and the multiplier measures the stochastic policy, whose tanh-squashed noise
    /// yaws less on average than the exported policy does (`reports/pilots/README.md`).
    #[serde(skip_serializing_if = "is_zero_usize")]
    pub probe_envs: usize,
    /// Which policy the run exports as `policy.bin`: `"last"` (the snapshot at the last
    /// step, the default) or `"best_probe"` (the policy at the end of the episode whose
    /// probes gained the most power with their mean cost at most `export_cost_max`; needs
    /// `probe_envs > 0`; the last snapshot goes to `last_policy.bin`). See
    /// `trainer/src/best_probe.rs`.
    #[serde(skip_serializing_if = "is_default")]
    pub export: PolicyExport,
    /// With `export = "best_probe"`: an episode is feasible when its probes' mean cost is at
    /// most this (1: within Delta_max by the training estimator). Not `cost_target`: the
    /// multiplier's margin keeps the learner's cost below the limit, and a pilot that selected
    /// by it found no steering episode feasible (`reports/pilots/README.md`).
    #[serde(skip_serializing_if = "is_one")]
    pub export_cost_max: f64,
    /// The critics (reward and cost) also read the measured cost Delta / Delta_max at the
    /// step's start, next to the agent's observation (the actor, and so the blob, does not):
    /// Delta is a 10-minute sliding-window quantity the six observations do not determine,
    /// so without it the cost critic has to guess the window's state from 5-minute means.
    /// A privileged-critic input, like the budget in safety-augmented RL (Saute RL).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub critic_sees_cost: bool,
    /// The per-step cost: `"delta_ratio"` (Delta / Delta_max, the default) or
    /// `"delta_excess"` (max(0, Delta - excess_from x Delta_max) / Delta_max: only the part
    /// of Delta above a threshold costs). Why the excess: on the paper's case the best
    /// static settings under 10 and 20 pp lie far below the concave hull of power gain
    /// against Delta (0 at yaw 0, +42.8 % at 30.3 pp), so no multiplier on a cost linear in
    /// Delta makes them optimal; the learner time-shares holding and full steering instead
    /// (`reports/pilots/README.md`). Every setting within the threshold costs 0 with the
    /// excess, so the best of them is what a large enough multiplier selects.
    #[serde(skip_serializing_if = "is_default")]
    pub cost: CostKind,
    /// With `cost = "delta_excess"`: the fraction of Delta_max above which Delta costs.
    #[serde(skip_serializing_if = "is_point_nine")]
    pub excess_from: f64,
    /// How the measured costs of one vector step become the multiplier's: `"mean"` over the
    /// probe environments (the default) or `"max"`, the worst probe's. Every probe runs on
    /// its own box, and Delta under the same policy differs between boxes by about 5 pp (one
    /// standard deviation, `reports/pilots/validated`): with the mean, half the boxes may
    /// break the limit while the pool's average keeps it; the worst of the probes pushes
    /// lambda until the policy keeps it on the higher-load boxes too.
    #[serde(skip_serializing_if = "is_default")]
    pub cost_pooling: CostPooling,
}

/// How one vector step's measured costs are pooled for the multiplier (`[lagrangian]
/// cost_pooling`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CostPooling {
    /// Their mean.
    #[default]
    Mean,
    /// Their maximum (the worst box).
    Max,
}

/// The Lagrangian method's per-step cost (`[lagrangian] cost`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CostKind {
    /// Delta / Delta_max.
    #[default]
    DeltaRatio,
    /// max(0, Delta - excess_from x Delta_max) / Delta_max.
    DeltaExcess,
}

fn is_point_nine(v: &f64) -> bool {
    *v == 0.9
}

/// Which policy a Lagrangian run exports (`[lagrangian] export`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolicyExport {
    /// The snapshot at the last step.
    #[default]
    Last,
    /// The best feasible episode's policy by the deterministic probes.
    BestProbe,
}

impl Default for LagrangianConfig {
    fn default() -> Self {
        LagrangianConfig {
            cost_target: 0.85,
            kp: 0.5,
            ki: 0.005,
            ki_below_target: 0.0,
            kd: 0.0,
            lambda_init: 0.0,
            lambda_max: 50.0,
            cost_ema: 0.9,
            warmup_steps: 0,
            cost_gamma: 0.0,
            probe_envs: 0,
            export: PolicyExport::Last,
            export_cost_max: 1.0,
            critic_sees_cost: false,
            cost: CostKind::DeltaRatio,
            excess_from: 0.9,
            cost_pooling: CostPooling::Mean,
        }
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            total_steps: 150_000,
            seed: 1,
            torch_threads: 2,
            threads: 2,
            updates_per_step: 1,
            checkpoint_every_episodes: 1,
            constraint: ConstraintMethod::Penalty,
            penalty_scale: 1.0,
            yaw_travel_cost: 0.0,
            warm_start_yaw_deg: Vec::new(),
            warm_start_static_boxes: 0,
            warm_start_static_margin: 0.9,
            warm_start_static_grid_deg: [5.0, 1.0],
            overlap_updates: false,
            actor_observes_yaw: true,
        }
    }
}
