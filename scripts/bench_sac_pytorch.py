#!/usr/bin/env python3
"""PyTorch baseline for the trainer's SAC update cost.

One CleanRL-style (sac_continuous_action.py semantics) SAC gradient update of the paper's
networks on random data, timed per agent update for three independent agents updated one
after another, as CleanRL's loop would run I-SAC on one process: separate networks and
torch.optim.Adam per agent, no replay sampling (the batches are drawn beforehand, as
`Sac::update` is timed on a given batch). `trainer`'s `gemm_rate::pytorch_baseline` runs this
and reads the one JSON line it prints on stdout; the FLOP count is the same formula as
`gemm_rate::sac_update_flops`, so the two runtimes can be put on one GFLOP/s axis.

Needs a Python where `import torch` works: scripts/setup-torch-python.sh makes one.
"""

import argparse
import json
import math
import os
import statistics
import sys
import time
import warnings

# The libtorch venv has no NumPy and the benchmark needs none; keep stderr to real problems.
warnings.filterwarnings("ignore", message="Failed to initialize NumPy")

import torch  # noqa: E402
import torch.nn as nn  # noqa: E402
import torch.nn.functional as F  # noqa: E402

OBS_DIM = 6
ACT_DIM = 1
LOG_STD_MIN = -5.0
LOG_STD_MAX = 2.0
GAMMA = 0.99
TAU = 0.005
POLICY_FREQUENCY = 2
CRITICS = 2
AGENTS = 3


class QNet(nn.Module):
    """(obs, action) -> hidden -> hidden -> 1, ReLU."""

    def __init__(self, obs_dim, hidden):
        super().__init__()
        self.fc1 = nn.Linear(obs_dim + ACT_DIM, hidden)
        self.fc2 = nn.Linear(hidden, hidden)
        self.fc3 = nn.Linear(hidden, 1)

    def forward(self, obs, act):
        h = F.relu(self.fc1(torch.cat([obs, act], 1)))
        return self.fc3(F.relu(self.fc2(h)))


class Policy(nn.Module):
    """obs -> hidden -> hidden -> (mean, log std squashed into [LOG_STD_MIN, LOG_STD_MAX])."""

    def __init__(self, obs_dim, hidden):
        super().__init__()
        self.fc1 = nn.Linear(obs_dim, hidden)
        self.fc2 = nn.Linear(hidden, hidden)
        self.fc_mean = nn.Linear(hidden, ACT_DIM)
        self.fc_logstd = nn.Linear(hidden, ACT_DIM)

    def forward(self, obs):
        h = F.relu(self.fc2(F.relu(self.fc1(obs))))
        log_std = torch.tanh(self.fc_logstd(h))
        log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (log_std + 1)
        return self.fc_mean(h), log_std

    def sample(self, obs):
        """A reparameterised tanh-Gaussian action in [-1, 1] and its log-probability."""
        mean, log_std = self(obs)
        dist = torch.distributions.Normal(mean, log_std.exp())
        x = dist.rsample()
        y = torch.tanh(x)
        # Action scale 1, bias 0: the trainer's actions are in [-1, 1].
        log_prob = dist.log_prob(x) - torch.log(1 - y.pow(2) + 1e-6)
        return y, log_prob.sum(1, keepdim=True)


class Agent:
    """One SAC learner: actor, twin critics with Polyak targets, tuned entropy coefficient."""

    def __init__(self, obs_dim, hidden):
        self.actor = Policy(obs_dim, hidden)
        self.qs = [QNet(obs_dim, hidden) for _ in range(CRITICS)]
        self.q_targets = [QNet(obs_dim, hidden) for _ in range(CRITICS)]
        for q, t in zip(self.qs, self.q_targets):
            t.load_state_dict(q.state_dict())
        self.q_params = [p for q in self.qs for p in q.parameters()]
        self.q_opt = torch.optim.Adam(self.q_params, lr=1e-3)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=3e-4)
        self.target_entropy = -float(ACT_DIM)
        self.log_alpha = torch.zeros(1, requires_grad=True)
        self.alpha = self.log_alpha.exp().item()
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=1e-3)
        self.step = 0

    def update(self, b):
        obs, act, rew, next_obs, done = b
        with torch.no_grad():
            next_a, next_logp = self.actor.sample(next_obs)
            next_q = torch.min(*[t(next_obs, next_a) for t in self.q_targets])
            next_q = next_q - self.alpha * next_logp
            target = rew.flatten() + (1 - done.flatten()) * GAMMA * next_q.view(-1)
        q_loss = sum(F.mse_loss(q(obs, act).view(-1), target) for q in self.qs)
        self.q_opt.zero_grad()
        q_loss.backward()
        self.q_opt.step()

        if self.step % POLICY_FREQUENCY == 0:
            # Delayed policy update, POLICY_FREQUENCY times (CleanRL, TD3 style). The critics'
            # parameters keep requires_grad, so this backward also fills their .grad, as in
            # CleanRL (q_opt.zero_grad() clears it before the next critic step).
            for _ in range(POLICY_FREQUENCY):
                pi, logp = self.actor.sample(obs)
                min_q = torch.min(*[q(obs, pi) for q in self.qs])
                actor_loss = (self.alpha * logp - min_q).mean()
                self.actor_opt.zero_grad()
                actor_loss.backward()
                self.actor_opt.step()

                with torch.no_grad():
                    _, logp = self.actor.sample(obs)
                alpha_loss = (-self.log_alpha.exp() * (logp + self.target_entropy)).mean()
                self.alpha_opt.zero_grad()
                alpha_loss.backward()
                self.alpha_opt.step()
                self.alpha = self.log_alpha.exp().item()

        with torch.no_grad():
            for q, t in zip(self.qs, self.q_targets):
                for p, tp in zip(q.parameters(), t.parameters()):
                    tp.data.copy_(TAU * p.data + (1 - TAU) * tp.data)
        self.step += 1


def linear_gemm(batch, inputs, outputs):
    """2 FLOPs per multiply-add of one [batch, inputs] x [inputs, outputs] product."""
    return 2 * batch * inputs * outputs


def update_flops(obs_dim, hidden, batch, critics, with_critic_weight_grads):
    """GEMM FLOPs of one agent update, averaged over a policy_frequency period; the same
    formula as trainer/src/gemm_rate.rs `sac_update_flops` (see its doc comment)."""
    b, h = batch, hidden
    q_in = obs_dim + ACT_DIM
    actor_fwd = linear_gemm(b, obs_dim, h) + linear_gemm(b, h, h) + 2 * linear_gemm(b, h, 1)
    q_fwd = linear_gemm(b, q_in, h) + linear_gemm(b, h, h) + linear_gemm(b, h, 1)
    q_input_grads_no_first = linear_gemm(b, h, h) + linear_gemm(b, h, 1)
    critic_phase = actor_fwd + critics * q_fwd + critics * q_fwd
    critic_phase += critics * (q_fwd + q_input_grads_no_first)
    actor_bwd = actor_fwd + linear_gemm(b, h, h) + 2 * linear_gemm(b, h, 1)
    actor_phase = actor_fwd + critics * q_fwd + critics * q_fwd + actor_bwd
    if with_critic_weight_grads:
        actor_phase += critics * q_fwd
    entropy_phase = actor_fwd
    return critic_phase + actor_phase + entropy_phase


def config_summary():
    """What torch.__config__.show() says about the BLAS, oneDNN, OpenMP and CPU capability of
    this build (its long compiler-flag line cut down to the settings that matter here)."""
    keep = ("Math Kernel Library", "MKL-DNN", "OpenMP", "CPU capability")
    settings = ("BLAS_INFO", "LAPACK_INFO", "USE_MKL", "USE_MKLDNN", "USE_OPENMP", "USE_CUDA")
    out = []
    for line in torch.__config__.show().splitlines():
        s = line.strip().lstrip("- ")
        if any(k in s for k in keep):
            out.append(s)
        elif s.startswith("Build settings:"):
            for kv in s[len("Build settings:") :].split(","):
                if kv.strip().split("=")[0] in settings:
                    out.append(kv.strip())
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=1, help="torch.set_num_threads")
    ap.add_argument("--updates", type=int, default=50, help="timed updates per agent per repeat")
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats (median reported)")
    ap.add_argument("--warmup", type=int, default=10, help="untimed updates per agent first")
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--hidden", type=int, default=256)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    if args.updates < 1 or args.updates % POLICY_FREQUENCY:
        ap.error(f"--updates must be a positive multiple of {POLICY_FREQUENCY}")
    if args.warmup % POLICY_FREQUENCY or args.repeats < 1 or args.threads < 1:
        ap.error("--warmup must be a multiple of 2; --repeats and --threads at least 1")

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    agents = [Agent(OBS_DIM, args.hidden) for _ in range(AGENTS)]

    def batch():
        n = args.batch
        return (
            torch.rand(n, OBS_DIM) * 2 - 1,
            torch.rand(n, ACT_DIM) * 2 - 1,
            torch.randn(n, 1),
            torch.rand(n, OBS_DIM) * 2 - 1,
            (torch.rand(n, 1) < 0.01).float(),
        )

    # A few batches per agent, cycled: fresh data without timing the sampling.
    batches = [[batch() for _ in range(4)] for _ in agents]

    def run(n):
        # Every step updates each agent once, one after another (not in parallel).
        for i in range(n):
            for a, bs in zip(agents, batches):
                a.update(bs[i % len(bs)])

    run(args.warmup)
    per_update_ms = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        run(args.updates)
        dt = time.perf_counter() - t0
        per_update_ms.append(1e3 * dt / (args.updates * AGENTS))

    flops = update_flops(OBS_DIM, args.hidden, args.batch, CRITICS, True)
    median = statistics.median(per_update_ms)
    out = {
        "ms_per_agent_update_median": median,
        "ms_per_agent_update_mean": statistics.fmean(per_update_ms),
        "ms_per_agent_update_repeats": per_update_ms,
        "threads": torch.get_num_threads(),
        "agents": AGENTS,
        "updates": args.updates,
        "repeats": args.repeats,
        "warmup": args.warmup,
        "batch": args.batch,
        "hidden": args.hidden,
        "obs_dim": OBS_DIM,
        "critics": CRITICS,
        "policy_frequency": POLICY_FREQUENCY,
        "mkl_cbwr": os.environ.get("MKL_CBWR"),
        "torch_version": torch.__version__,
        "mkl_available": torch.backends.mkl.is_available(),
        "mkldnn_available": torch.backends.mkldnn.is_available(),
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "config": config_summary(),
        "flops_per_update": flops,
        "flops_per_update_without_critic_weight_grads": update_flops(
            OBS_DIM, args.hidden, args.batch, CRITICS, False
        ),
        "gflops": flops / (median * 1e6),
        "python": sys.version.split()[0],
    }
    assert all(math.isfinite(x) and x > 0 for x in per_update_ms)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
