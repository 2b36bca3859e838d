//! What a SAC update should cost, measured in the same run as what it does cost: the exact
//! GEMM FLOP count of one agent update ([`sac_update_flops`]), this machine's f32 GEMM rate at
//! the networks' size through tch ([`gemm_gflops`]), and the same update written in PyTorch,
//! CleanRL style, run as a child process ([`pytorch_baseline`], `scripts/bench_sac_pytorch.py`).
//! Dividing the FLOPs by a measured update time gives an achieved GFLOP/s that can be set
//! against the GEMM rate and against PyTorch on the same machine, in the same minute, under the
//! same load, which timings taken on different days cannot be.

use crate::error::{Error, IoAt, Result};
use serde::Deserialize;
use std::path::Path;
use std::process::Command;
use std::time::Instant;
use tch::{Device, Kind, Tensor};

/// GEMM FLOPs (2 per multiply-add) of one SAC agent update, by phase, for the trainer's
/// networks: actor obs -> h -> h -> (mean, log-std) heads of 1, and `critics` Q networks
/// (obs + 1) -> h -> h -> 1, batch B. Only the matrix products are counted; bias adds, bias
/// gradients (row sums), activations, the tanh-Gaussian, the losses, Adam and the Polyak
/// update are element-wise and reported as parameter counts ([`UpdateFlops::actor_params`],
/// [`UpdateFlops::critic_params`]) from which their cost follows.
///
/// A linear layer i -> o costs `L(i, o) = 2 B i o` forward, the same again for its weight
/// gradient, and the same again for its input gradient, which autograd skips for a first
/// layer whose input (observations, stored actions) needs none. With
/// `A = L(obs, h) + L(h, h) + 2 L(h, 1)` (actor forward) and
/// `Q = L(obs + 1, h) + L(h, h) + L(h, 1)` (one critic forward):
///
/// - critic phase, every update: target actor forward on the next observations `A`; target
///   critics `c Q`; critics forward `c Q`; critics backward `c (Q + L(h, h) + L(h, 1))`
///   (weight gradients of all three layers, input gradients of layers 2 and 3).
/// - actor phase: CleanRL runs `policy_frequency` actor iterations every `policy_frequency`-th
///   critic update, so per critic update on average exactly one iteration, whatever the
///   frequency: actor forward `A`; critics forward on (obs, pi) `c Q`; backward through the
///   critics to the action `c Q` (input gradients of all three layers); the critics' weight
///   gradients `c Q`, which PyTorch (CleanRL) and `Sac::update` both compute, since the
///   critics' parameters require gradients, and then discard — counted only in
///   [`UpdateFlops::total`]`(true)`; actor backward `A + L(h, h) + 2 L(h, 1)` (weight gradients
///   of all four layers, input gradients of layer 2 and of the two heads).
/// - entropy phase (autotuned alpha), once per actor iteration: actor forward without
///   gradients `A`.
///
/// With c critics: `total(true) = 5A + L(h,h) + 2L(h,1) + 7cQ + c(L(h,h) + L(h,1))`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UpdateFlops {
    /// Critic phase: the target actor on the next observations (no gradients).
    pub target_actor_forward: u64,
    /// Critic phase: the target critics on (next obs, next action).
    pub target_critics_forward: u64,
    /// Critic phase: the critics on the stored (obs, action).
    pub critics_forward: u64,
    /// Critic phase: the critics' backward (weight gradients, input gradients above layer 1).
    pub critics_backward: u64,
    /// Actor phase, per critic update: the actor on the observations.
    pub actor_forward: u64,
    /// Actor phase, per critic update: the critics on (obs, sampled action).
    pub actor_critics_forward: u64,
    /// Actor phase, per critic update: back through the critics to the action (input grads).
    pub actor_critics_input_grads: u64,
    /// Actor phase, per critic update: the critics' weight gradients that the actor loss also
    /// produces and the update discards (see [`UpdateFlops::total`]).
    pub actor_critics_weight_grads: u64,
    /// Actor phase, per critic update: the actor's backward.
    pub actor_backward: u64,
    /// Entropy phase, per critic update: the actor forward (no gradients) for the alpha loss.
    pub entropy_forward: u64,
    /// Critic updates per delayed policy update (the phases above are averaged over them).
    pub policy_frequency: usize,
    /// Actor parameters (each costs one Adam step per actor iteration).
    pub actor_params: u64,
    /// Parameters of all critics (each costs one Adam step and one Polyak update per update).
    pub critic_params: u64,
}

impl UpdateFlops {
    /// The critic phase: target actor and critics, critics forward and backward.
    pub fn critic_phase(&self) -> u64 {
        self.target_actor_forward
            + self.target_critics_forward
            + self.critics_forward
            + self.critics_backward
    }

    /// The actor phase per critic update, with or without the critics' discarded weight
    /// gradients (PyTorch and `Sac::update` compute them: `true` is what runs).
    pub fn actor_phase(&self, with_critic_weight_grads: bool) -> u64 {
        let weight_grads = if with_critic_weight_grads {
            self.actor_critics_weight_grads
        } else {
            0
        };
        self.actor_forward
            + self.actor_critics_forward
            + self.actor_critics_input_grads
            + weight_grads
            + self.actor_backward
    }

    /// The entropy phase per critic update.
    pub fn entropy_phase(&self) -> u64 {
        self.entropy_forward
    }

    /// GEMM FLOPs of one agent update, averaged over a policy period.
    pub fn total(&self, with_critic_weight_grads: bool) -> u64 {
        self.critic_phase() + self.actor_phase(with_critic_weight_grads) + self.entropy_phase()
    }

    /// GEMM FLOPs of one whole policy period: `policy_frequency` critic updates, one of which
    /// runs the `policy_frequency` actor and entropy iterations.
    pub fn period_total(&self, with_critic_weight_grads: bool) -> u64 {
        self.total(with_critic_weight_grads) * self.policy_frequency as u64
    }
}

/// The GEMM FLOPs of one SAC agent update with `obs_dim` observations and one action, hidden
/// width `hidden`, minibatch `batch`, a delayed policy update every `policy_frequency` critic
/// updates (0 is taken as 1, as the trainer does) and `critics` Q networks (2 today, 4 with
/// twin cost critics; all of them enter the actor loss). See [`UpdateFlops`] for the formulas.
pub fn sac_update_flops(
    obs_dim: i64,
    hidden: i64,
    batch: i64,
    policy_frequency: usize,
    critics: usize,
) -> UpdateFlops {
    let (obs, h, b, c) = (obs_dim as u64, hidden as u64, batch as u64, critics as u64);
    let l = |i: u64, o: u64| 2 * b * i * o;
    let actor_fwd = l(obs, h) + l(h, h) + 2 * l(h, 1);
    let q_fwd = l(obs + 1, h) + l(h, h) + l(h, 1);
    let q_upper_input_grads = l(h, h) + l(h, 1);
    let linear_params = |i: u64, o: u64| i * o + o;
    UpdateFlops {
        target_actor_forward: actor_fwd,
        target_critics_forward: c * q_fwd,
        critics_forward: c * q_fwd,
        critics_backward: c * (q_fwd + q_upper_input_grads),
        actor_forward: actor_fwd,
        actor_critics_forward: c * q_fwd,
        actor_critics_input_grads: c * q_fwd,
        actor_critics_weight_grads: c * q_fwd,
        actor_backward: actor_fwd + l(h, h) + 2 * l(h, 1),
        entropy_forward: actor_fwd,
        policy_frequency: policy_frequency.max(1),
        actor_params: linear_params(obs, h) + linear_params(h, h) + 2 * linear_params(h, 1),
        critic_params: c * (linear_params(obs + 1, h) + linear_params(h, h) + linear_params(h, 1)),
    }
}

/// f32 GEMM rate, GFLOP/s, of an `n` x `n` by `n` x `n` product through tch on the CPU with
/// `threads` libtorch threads: the SAC update's GEMMs are this size (256) and smaller, so this
/// is the rate its matrix work could reach here, now. Each product is timed on its own (so
/// the OpenMP fork and join each of the update's GEMMs pays is in it) into a preallocated
/// output, after a warm-up (ten products or a tenth of `min_secs`, whichever is longer), until
/// `min_secs` have passed and at least five were timed; the **median** is returned, not the
/// best, because on a shared machine the best measures a moment nobody else was running.
/// MKL reads `MKL_CBWR` once, at its first call, so the kernel choice is the process's
/// environment's. The libtorch thread count is restored afterwards.
///
/// # Panics
/// If `n` or `threads` is 0 or `min_secs` is not finite.
pub fn gemm_gflops(n: i64, threads: usize, min_secs: f64) -> f64 {
    assert!(
        n > 0 && threads > 0 && min_secs.is_finite(),
        "gemm_gflops({n}, {threads}, {min_secs})"
    );
    let previous = tch::get_num_threads();
    tch::set_num_threads(threads as i32);
    let opts = (Kind::Float, Device::Cpu);
    let a = Tensor::rand([n, n], opts);
    let b = Tensor::rand([n, n], opts);
    let out = Tensor::empty([n, n], opts);
    let rate = median_rate(2.0 * (n as f64).powi(3), min_secs, || {
        let _ = a.mm_out(&out, &b);
    });
    tch::set_num_threads(previous);
    rate
}

/// GFLOP/s of `product` (`flops` each): timed one call at a time after a warm-up (ten calls
/// or a tenth of `min_secs`, whichever is longer) until `min_secs` have passed and at least
/// five were timed; the median.
fn median_rate(flops: f64, min_secs: f64, mut product: impl FnMut()) -> f64 {
    let warm = Instant::now();
    let mut warm_calls = 0;
    while warm_calls < 10 || warm.elapsed().as_secs_f64() < 0.1 * min_secs {
        product();
        warm_calls += 1;
    }
    let mut rates = Vec::new();
    let start = Instant::now();
    while rates.len() < 5 || start.elapsed().as_secs_f64() < min_secs {
        let t0 = Instant::now();
        product();
        rates.push(flops / t0.elapsed().as_secs_f64().max(1e-12) / 1e9);
    }
    rates.sort_by(f64::total_cmp);
    rates[rates.len() / 2]
}

/// The same rate for the Rust products the update uses (`fma_gemm.rs`, [`crate::fma_gemm::
/// best_path`], shared out over `threads` libtorch threads as in training), measured the
/// same way as [`gemm_gflops`]: one product at a time into a preallocated output, the
/// median after a warm-up.
///
/// # Panics
/// If `n` or `threads` is 0 or `min_secs` is not finite.
pub fn rust_gemm_gflops(n: usize, threads: usize, min_secs: f64) -> f64 {
    assert!(
        n > 0 && threads > 0 && min_secs.is_finite(),
        "rust_gemm_gflops({n}, {threads}, {min_secs})"
    );
    rust_products_rate(n, 1, threads, min_secs, false)
}

/// The Rust products' rate on the shape the update's products have: `groups` products of
/// `n x n` by `n x n` in one [`crate::fma_gemm::group_gemm`] call (the critics' layers are
/// six such groups for three agents), the forward's start and finish (bias, ReLU), every
/// group's A, B and C distinct. With the paper's sizes they do not fit in L2 together (six
/// groups of 768 KB against 2 MB here), so each group's operands come from L3, as in the
/// update, where every product reads what earlier operations wrote; [`rust_gemm_gflops`]
/// repeats one product on matrices that stay in L2. Measured as [`rust_gemm_gflops`] (the
/// median after a warm-up), FLOPs counted over the groups.
///
/// # Panics
/// If `n`, `groups` or `threads` is 0 or `min_secs` is not finite.
pub fn rust_grouped_gemm_gflops(n: usize, groups: usize, threads: usize, min_secs: f64) -> f64 {
    assert!(
        n > 0 && groups > 0 && threads > 0 && min_secs.is_finite(),
        "rust_grouped_gemm_gflops({n}, {groups}, {threads}, {min_secs})"
    );
    rust_products_rate(n, groups, threads, min_secs, true)
}

/// `groups` products of `n x n` by `n x n` in one `group_gemm` call, distinct operands per
/// group, with the forward's bias and ReLU (`forward`) or from zero to a plain store; the
/// median rate over the groups' FLOPs with `threads` libtorch threads (restored after).
fn rust_products_rate(
    n: usize,
    groups: usize,
    threads: usize,
    min_secs: f64,
    forward: bool,
) -> f64 {
    use crate::fma_gemm::{aligned, group_gemm, Finish, Layout, Start};
    let previous = tch::get_num_threads();
    tch::set_num_threads(threads as i32);
    // Each matrix at a 64-byte boundary, as libtorch places the update's tensors: B is read
    // in place, and with its rows across cache lines (a `Vec`'s 16-byte alignment, by the
    // allocator's chance) this product ran 10-40 % slower here, which made the rate, and
    // every efficiency against it, depend on where the allocator put B.
    let len = groups * n * n;
    let (mut ab, mut bb, mut cb) = (Vec::new(), Vec::new(), Vec::new());
    let (a, b, c) = (
        aligned(&mut ab, len),
        aligned(&mut bb, len),
        aligned(&mut cb, len),
    );
    for (i, v) in a.iter_mut().enumerate() {
        *v = ((i * 7919) % 1000) as f32 / 1000.0;
    }
    for (i, v) in b.iter_mut().enumerate() {
        *v = ((i * 104_729) % 1000) as f32 / 1000.0;
    }
    let bias = vec![0.01f32; groups * n];
    let (start, finish) = if forward {
        (Start::Bias(&bias), Finish::Relu)
    } else {
        (Start::Zero, Finish::Plain)
    };
    let (a, b) = (&*a, &*b);
    let product = || {
        group_gemm(
            c,
            a,
            Layout::RowMajor,
            b,
            Layout::RowMajor,
            (groups, n, n, n),
            start,
            finish,
        )
    };
    let rate = median_rate(2.0 * groups as f64 * (n as f64).powi(3), min_secs, product);
    tch::set_num_threads(previous);
    rate
}

/// What `scripts/bench_sac_pytorch.py` measured: the CleanRL-style PyTorch SAC update of the
/// same networks, per agent update, and the build and environment it ran with.
#[derive(Clone, Debug, Deserialize)]
pub struct PytorchTiming {
    /// Milliseconds per agent update, median of the repeats.
    #[serde(rename = "ms_per_agent_update_median")]
    pub ms_median: f64,
    /// Milliseconds per agent update, mean of the repeats.
    #[serde(rename = "ms_per_agent_update_mean")]
    pub ms_mean: f64,
    /// Milliseconds per agent update of each repeat.
    #[serde(rename = "ms_per_agent_update_repeats")]
    pub ms_repeats: Vec<f64>,
    /// `torch.get_num_threads()` while timing.
    pub threads: usize,
    /// Agents updated one after another per step.
    pub agents: usize,
    /// Timed updates per agent per repeat.
    pub updates: usize,
    /// Timed repeats.
    pub repeats: usize,
    /// Minibatch rows.
    pub batch: i64,
    /// Hidden width.
    pub hidden: i64,
    /// Observation size.
    pub obs_dim: i64,
    /// Q networks per agent.
    pub critics: usize,
    /// Critic updates per delayed policy update.
    pub policy_frequency: usize,
    /// `MKL_CBWR` as the script saw it (None: unset, MKL picks kernels by CPU).
    pub mkl_cbwr: Option<String>,
    /// `torch.__version__`.
    pub torch_version: String,
    /// `torch.backends.mkl.is_available()`.
    pub mkl_available: bool,
    /// `torch.backends.mkldnn.is_available()` (oneDNN).
    pub mkldnn_available: bool,
    /// `torch.backends.cpu.get_cpu_capability()`: ATen's element-wise kernel level.
    pub cpu_capability: String,
    /// The MKL, oneDNN, OpenMP and build-setting lines of `torch.__config__.show()`.
    pub config: Vec<String>,
    /// The script's GEMM FLOP count per update (checked against [`sac_update_flops`]).
    pub flops_per_update: u64,
    /// `flops_per_update` over the median time, GFLOP/s.
    pub gflops: f64,
}

impl PytorchTiming {
    /// Read the script's stdout: its last non-empty line must be the JSON object, with a
    /// positive finite median and the FLOP count [`sac_update_flops`] gives for its shapes
    /// (a script whose count drifted from this module's would make the GFLOP/s incomparable).
    /// `script` names the source in the error.
    pub fn from_output(stdout: &str, script: &Path) -> Result<Self> {
        let bad = |reason: String| Error::Malformed {
            path: script.to_path_buf(),
            reason,
        };
        let line = stdout
            .lines()
            .rev()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .ok_or_else(|| bad("printed nothing on stdout".into()))?;
        let t: PytorchTiming = serde_json::from_str(line).map_err(|e| {
            bad(format!(
                "stdout's last line is not its JSON ({e}): {line:.200}"
            ))
        })?;
        if !(t.ms_median.is_finite() && t.ms_median > 0.0) {
            return Err(bad(format!("median {} ms per update", t.ms_median)));
        }
        let want = sac_update_flops(t.obs_dim, t.hidden, t.batch, t.policy_frequency, t.critics)
            .total(true);
        if t.flops_per_update != want {
            return Err(bad(format!(
                "counts {} FLOPs per update, gemm_rate::sac_update_flops {want}",
                t.flops_per_update
            )));
        }
        Ok(t)
    }
}

/// Run the PyTorch baseline `script` (`scripts/bench_sac_pytorch.py`) with `python` (from
/// `scripts/setup-torch-python.sh`) on `threads` threads and read its JSON line. `env` is
/// added to the child's environment; a pair with an empty value removes that variable, so a
/// process that set `MKL_CBWR=AVX2` for itself (`portable_kernels`) can still ask for a
/// native-kernel baseline with `("MKL_CBWR", "")`.
///
/// Errors: [`Error::Io`] naming `python` if it cannot be started, naming `script` if it exits
/// unsuccessfully (the message carries the end of its stderr); [`Error::Malformed`] naming
/// `script` if its output is not the expected JSON.
pub fn pytorch_baseline(
    python: &Path,
    script: &Path,
    threads: usize,
    env: &[(&str, &str)],
) -> Result<PytorchTiming> {
    let mut cmd = Command::new(python);
    cmd.arg(script).arg("--threads").arg(threads.to_string());
    for (k, v) in env {
        if v.is_empty() {
            cmd.env_remove(k);
        } else {
            cmd.env(k, v);
        }
    }
    let out = cmd.output().at(python)?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(5).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(Error::Io {
            path: script.to_path_buf(),
            source: std::io::Error::other(format!(
                "{} exited with {}: {}",
                python.display(),
                out.status,
                tail.join(" | ")
            )),
        });
    }
    PytorchTiming::from_output(&String::from_utf8_lossy(&out.stdout), script)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's networks, counted by hand: with obs 6, h = B = 256, a linear layer costs
    /// L(i, o) = 2 * 256 * i * o = 512 i o, so A = 512 (6*256 + 256*256 + 2*256) = 512 * 67,584
    /// = 34,603,008 and Q = 512 (7*256 + 256*256 + 256) = 512 * 67,584 = 34,603,008 too;
    /// L(h, h) + L(h, 1) = 512 * 65,792 = 33,685,504 and L(h, h) + 2 L(h, 1) = 512 * 66,048 =
    /// 33,816,576.
    #[test]
    fn paper_networks_flops_by_hand() {
        let f = sac_update_flops(6, 256, 256, 2, 2);
        let a = 34_603_008;
        let q = 34_603_008;
        assert_eq!(f.target_actor_forward, a);
        assert_eq!(f.target_critics_forward, 2 * q);
        assert_eq!(f.critics_forward, 2 * q);
        assert_eq!(f.critics_backward, 2 * (q + 33_685_504));
        assert_eq!(f.critic_phase(), 309_592_064);
        assert_eq!(f.actor_backward, a + 33_816_576);
        assert_eq!(f.actor_phase(false), 241_434_624);
        assert_eq!(f.actor_phase(true), 310_640_640);
        assert_eq!(f.entropy_phase(), a);
        assert_eq!(f.total(true), 654_835_712);
        assert_eq!(f.total(false), 585_629_696);
        assert_eq!(f.period_total(true), 2 * 654_835_712);
        // Actor 6*256+256 + 256*256+256 + 2*(256+1); each critic 7*256+256 + 256*256+256 + 257.
        assert_eq!(f.actor_params, 68_098);
        assert_eq!(f.critic_params, 2 * 68_097);
    }

    /// Twin cost critics double every critic term; the actor-only terms stay.
    #[test]
    fn four_critics_by_hand() {
        let f = sac_update_flops(6, 256, 256, 2, 4);
        // Critic phase: A + 4Q + 4Q + 4(Q + 33,685,504).
        assert_eq!(
            f.critic_phase(),
            34_603_008 + 12 * 34_603_008 + 4 * 33_685_504
        );
        assert_eq!(f.critic_phase(), 584_581_120);
        assert_eq!(
            f.actor_phase(true),
            2 * 34_603_008 + 33_816_576 + 12 * 34_603_008
        );
        assert_eq!(f.total(true), 584_581_120 + 518_258_688 + 34_603_008);
        assert_eq!(f.total(false), 1_137_442_816 - 4 * 34_603_008);
    }

    /// A tiny case from first principles: obs 1, h 2, B 1, one critic. L(i, o) = 2 i o.
    #[test]
    fn tiny_network_by_hand() {
        let f = sac_update_flops(1, 2, 1, 1, 1);
        // A = L(1,2) + L(2,2) + 2 L(2,1) = 4 + 8 + 8 = 20; Q = L(2,2) + L(2,2) + L(2,1) = 20.
        assert_eq!(f.actor_forward, 20);
        assert_eq!(f.critics_forward, 20);
        // Critics backward: Q + L(2,2) + L(2,1) = 20 + 8 + 4.
        assert_eq!(f.critics_backward, 32);
        // Actor backward: A + L(2,2) + 2 L(2,1) = 20 + 8 + 8.
        assert_eq!(f.actor_backward, 36);
        assert_eq!(
            f.total(true),
            (20 + 20 + 20 + 32) + (20 + 20 + 20 + 20 + 36) + 20
        );
    }

    /// The actor phase is per critic update, so the policy frequency leaves the average alone.
    #[test]
    fn policy_frequency_only_scales_the_period() {
        let one = sac_update_flops(6, 256, 256, 1, 2);
        let two = sac_update_flops(6, 256, 256, 2, 2);
        assert_eq!(one.total(true), two.total(true));
        assert_eq!(sac_update_flops(6, 256, 256, 0, 2).policy_frequency, 1);
        assert_eq!(two.period_total(false), 2 * two.total(false));
    }

    fn good_line() -> String {
        format!(
            concat!(
                r#"{{"ms_per_agent_update_median": 15.5, "ms_per_agent_update_mean": 15.6, "#,
                r#""ms_per_agent_update_repeats": [15.5, 15.7], "threads": 1, "agents": 3, "#,
                r#""updates": 50, "repeats": 2, "warmup": 10, "batch": 256, "hidden": 256, "#,
                r#""obs_dim": 6, "critics": 2, "policy_frequency": 2, "mkl_cbwr": null, "#,
                r#""torch_version": "2.13.0+cu130", "mkl_available": true, "#,
                r#""mkldnn_available": true, "cpu_capability": "AVX512", "config": ["x"], "#,
                r#""flops_per_update": {}, "gflops": 42.2, "python": "3.11.7"}}"#
            ),
            654_835_712u64
        )
    }

    #[test]
    fn parser_reads_the_scripts_line() {
        let out = format!("a warning\n{}\n\n", good_line());
        let t = PytorchTiming::from_output(&out, Path::new("s.py")).unwrap();
        assert_eq!(t.ms_median, 15.5);
        assert_eq!(t.threads, 1);
        assert_eq!(t.mkl_cbwr, None);
        assert_eq!(t.flops_per_update, 654_835_712);
    }

    #[test]
    fn parser_rejects_garbage() {
        let script = Path::new("bench_sac_pytorch.py");
        let wrong_flops = good_line().replace("654835712", "654835713");
        let zero_time = good_line().replace(r#"median": 15.5"#, r#"median": 0.0"#);
        let truncated = good_line()[..60].to_string();
        for out in [
            "",
            "\n  \n",
            "Traceback (most recent call last):",
            "{}",
            "[1, 2]",
            "{\"ms_per_agent_update_median\": \"fast\"}",
            truncated.as_str(),
            wrong_flops.as_str(),
            zero_time.as_str(),
        ] {
            match PytorchTiming::from_output(out, script) {
                Err(Error::Malformed { path, .. }) => assert_eq!(path, script),
                other => panic!("{out:?} gave {other:?}"),
            }
        }
    }

    #[test]
    fn a_missing_python_is_an_io_error() {
        let py = Path::new("/nonexistent/python3");
        match pytorch_baseline(py, Path::new("x.py"), 1, &[]) {
            Err(Error::Io { path, .. }) => assert_eq!(path, py),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_failing_script_is_an_io_error_naming_it() {
        let script = Path::new("/nonexistent/bench.py");
        // `sh /nonexistent/bench.py --threads 1` exits non-zero.
        match pytorch_baseline(Path::new("sh"), script, 1, &[("MKL_CBWR", "")]) {
            Err(Error::Io { path, source }) => {
                assert_eq!(path, script);
                assert!(source.to_string().contains("exited with"), "{source}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn rust_gemm_rate_is_positive() {
        let r = rust_gemm_gflops(32, 1, 0.01);
        assert!(r.is_finite() && r > 0.0, "{r}");
    }

    #[test]
    fn rust_grouped_gemm_rate_is_positive() {
        let r = rust_grouped_gemm_gflops(32, 3, 1, 0.01);
        assert!(r.is_finite() && r > 0.0, "{r}");
    }

    #[test]
    fn gemm_rate_is_positive() {
        let r = gemm_gflops(32, 1, 0.0);
        assert!(r.is_finite() && r > 0.0, "{r}");
    }
}
