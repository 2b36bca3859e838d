"""Independent SAC (I-SAC) in PyTorch on wakesteer's PettingZoo environment, CleanRL style,
in one file: one actor and twin critics per turbine, each seeing only its own turbine's
observation and action, the shared reward; the paper's settings (the config's [sac]
section) by default. At the end the actors are exported with ``wakesteer.export_torch``
straight from their ``nn.Module``s, the blob is loaded back with ``wakesteer.Policy`` and
evaluated with the turbines' runtime controllers in the loop (the code that runs on the
Cortex-M4F), and the runtime's raw actions are compared with the torch actors' on the same
observations.

    python examples/python/isac.py --config configs/quick.toml --seed 1
    python examples/python/isac.py --config python/tests/small.toml --total-steps 300 \\
        --learning-starts 100 --batch-size 32 --hidden 32 --out /tmp/isac   # smoke run

Writes ``<out>/policy.bin`` and ``<out>/curve.csv`` (step, episode return, mean r_power).
"""

from __future__ import annotations

import argparse
import csv
import os
import random
import time
import tomllib

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import wakesteer

LOG_STD_MAX, LOG_STD_MIN = 2, -5


class Actor(nn.Module):
    """CleanRL's SAC actor for one turbine: 6 -> hidden -> hidden -> (mean, log std); the
    deterministic action is tanh(mean), which is what the blob stores (action scale 1)."""

    def __init__(self, obs_dim, hidden):
        super().__init__()
        self.fc1 = nn.Linear(obs_dim, hidden)
        self.fc2 = nn.Linear(hidden, hidden)
        self.fc_mean = nn.Linear(hidden, 1)
        self.fc_logstd = nn.Linear(hidden, 1)

    def forward(self, x):
        x = F.relu(self.fc2(F.relu(self.fc1(x))))
        log_std = torch.tanh(self.fc_logstd(x))
        log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (log_std + 1)
        return self.fc_mean(x), log_std

    def get_action(self, x):
        mean, log_std = self(x)
        normal = torch.distributions.Normal(mean, log_std.exp())
        x_t = normal.rsample()
        y_t = torch.tanh(x_t)
        log_prob = normal.log_prob(x_t) - torch.log(1 - y_t.pow(2) + 1e-6)
        return y_t, log_prob.sum(1, keepdim=True), torch.tanh(mean)


class QNetwork(nn.Module):
    def __init__(self, obs_dim, hidden):
        super().__init__()
        self.fc1 = nn.Linear(obs_dim + 1, hidden)
        self.fc2 = nn.Linear(hidden, hidden)
        self.fc3 = nn.Linear(hidden, 1)

    def forward(self, x, a):
        return self.fc3(F.relu(self.fc2(F.relu(self.fc1(torch.cat([x, a], 1))))))


class Learner:
    """One turbine's SAC: actor, twin critics and targets, entropy coefficient, replay."""

    def __init__(self, obs_dim, a):
        h = a.hidden
        self.actor = Actor(obs_dim, h)
        self.qf1, self.qf2 = QNetwork(obs_dim, h), QNetwork(obs_dim, h)
        self.qf1_t, self.qf2_t = QNetwork(obs_dim, h), QNetwork(obs_dim, h)
        self.qf1_t.load_state_dict(self.qf1.state_dict())
        self.qf2_t.load_state_dict(self.qf2.state_dict())
        self.q_opt = torch.optim.Adam(list(self.qf1.parameters()) + list(self.qf2.parameters()), lr=a.q_lr)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=a.policy_lr)
        self.target_entropy = -1.0
        self.log_alpha = torch.tensor([float(np.log(a.alpha_init))], requires_grad=True)
        self.a_opt = torch.optim.Adam([self.log_alpha], lr=a.alpha_lr)
        self.alpha = self.log_alpha.exp().item() if a.autotune else a.alpha
        n = min(a.buffer_size, a.total_steps)
        self.obs = np.zeros((n, obs_dim), np.float32)
        self.next_obs = np.zeros((n, obs_dim), np.float32)
        self.act = np.zeros((n, 1), np.float32)
        self.rew = np.zeros((n, 1), np.float32)
        self.size, self.pos, self.cap = 0, 0, n

    def store(self, o, a, r, o2):
        # Truncation only (no terminal states): always bootstrap.
        i = self.pos
        self.obs[i], self.act[i], self.rew[i], self.next_obs[i] = o, a, r, o2
        self.pos = (i + 1) % self.cap
        self.size = min(self.size + 1, self.cap)

    def update(self, a, step, rng):
        idx = rng.integers(0, self.size, a.batch_size)
        o, act, r, o2 = (torch.from_numpy(x[idx]) for x in (self.obs, self.act, self.rew, self.next_obs))
        with torch.no_grad():
            na, nlp, _ = self.actor.get_action(o2)
            q_next = torch.min(self.qf1_t(o2, na), self.qf2_t(o2, na)) - self.alpha * nlp
            target = r + a.gamma * q_next
        q1, q2 = self.qf1(o, act), self.qf2(o, act)
        q_loss = F.mse_loss(q1, target) + F.mse_loss(q2, target)
        self.q_opt.zero_grad()
        q_loss.backward()
        self.q_opt.step()
        if step % a.policy_frequency == 0:
            for _ in range(a.policy_frequency):
                pi, lp, _ = self.actor.get_action(o)
                actor_loss = (self.alpha * lp - torch.min(self.qf1(o, pi), self.qf2(o, pi))).mean()
                self.actor_opt.zero_grad()
                actor_loss.backward()
                self.actor_opt.step()
                if a.autotune:
                    with torch.no_grad():
                        _, lp, _ = self.actor.get_action(o)
                    alpha_loss = (-self.log_alpha.exp() * (lp + self.target_entropy)).mean()
                    self.a_opt.zero_grad()
                    alpha_loss.backward()
                    self.a_opt.step()
                    self.alpha = self.log_alpha.exp().item()
        if step % a.target_network_frequency == 0:
            for net, tgt in ((self.qf1, self.qf1_t), (self.qf2, self.qf2_t)):
                for p, tp in zip(net.parameters(), tgt.parameters()):
                    tp.data.copy_(a.tau * p.data + (1 - a.tau) * tp.data)
        return q_loss.item()


def parse():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default="configs/quick.toml")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="out/isac-py")
    p.add_argument("--eval-seed", type=int, default=1000)
    p.add_argument("--eval-steps", type=int, default=None, help="default: one episode")
    p.add_argument("--torch-threads", type=int, default=1)
    # The config's [sac] and [train] values are the defaults; these override them.
    for k, t in [("total_steps", int), ("hidden", int), ("gamma", float), ("tau", float),
                 ("batch_size", int), ("buffer_size", int), ("learning_starts", int),
                 ("policy_lr", float), ("q_lr", float), ("alpha_lr", float),
                 ("policy_frequency", int), ("target_network_frequency", int), ("alpha", float),
                 ("alpha_init", float)]:
        p.add_argument("--" + k.replace("_", "-"), type=t, default=None)
    p.add_argument("--no-autotune", action="store_true")
    p.add_argument("--max-action-gap", type=float, default=None,
                   help="exit 1 unless the runtime's actions are within this of torch's (smoke test)")
    return p.parse_args()


def main():
    a = parse()
    env = wakesteer.ParallelEnv(a.config)
    cfg = tomllib.loads(env.config_toml)
    for k, v in {**cfg["sac"], "total_steps": cfg["train"]["total_steps"]}.items():
        if getattr(a, k, None) is None:
            setattr(a, k, v)
    a.autotune = cfg["sac"]["autotune"] and not a.no_autotune
    random.seed(a.seed)
    np.random.seed(a.seed)
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.torch_threads)
    rng = np.random.default_rng(a.seed)
    names = env.possible_agents
    obs_dim = env.observation_space(names[0]).shape[0]
    learners = [Learner(obs_dim, a) for _ in names]
    os.makedirs(a.out, exist_ok=True)
    curve = open(os.path.join(a.out, "curve.csv"), "w", newline="")
    log = csv.writer(curve)
    log.writerow(["step", "episode_return", "mean_r_power", "q_loss", "sps"])
    obs, _ = env.reset(seed=a.seed)
    ep_ret, ep_rp, ep_len, q_loss, t0 = 0.0, 0.0, 0, float("nan"), time.time()
    for step in range(a.total_steps):
        if step < a.learning_starts:
            acts = {n: rng.uniform(-1, 1, 1).astype(np.float32) for n in names}
        else:
            with torch.no_grad():
                acts = {n: l.actor.get_action(torch.from_numpy(obs[n][None]))[0][0].numpy()
                        for n, l in zip(names, learners)}
        next_obs, rew, _, trunc, infos = env.step(acts)
        for n, l in zip(names, learners):
            l.store(obs[n], acts[n], rew[n], next_obs[n])
        ep_ret += rew[names[0]]
        ep_rp += infos[names[0]]["r_power"]
        ep_len += 1
        obs = next_obs
        if step >= a.learning_starts:
            q_loss = np.mean([l.update(a, step, rng) for l in learners])
        if trunc[names[0]]:
            sps = (step + 1) / (time.time() - t0)
            log.writerow([step + 1, f"{ep_ret:.4f}", f"{ep_rp / ep_len:.5f}", f"{q_loss:.4g}", f"{sps:.0f}"])
            curve.flush()
            print(f"step {step + 1}: episode return {ep_ret:.3f}, mean r_power {ep_rp / ep_len:+.4f}, {sps:.0f} steps/s")
            obs, _ = env.reset()
            ep_ret, ep_rp, ep_len = 0.0, 0.0, 0
    curve.close()

    # Export straight from the modules: the deterministic action tanh(fc_mean(...)).
    path = os.path.join(a.out, "policy.bin")
    wakesteer.export_torch({i: l.actor for i, l in enumerate(learners)}, a.config, path,
                           names=["fc1", "fc2", "fc_mean"], activations=["relu", "relu", "tanh"],
                           seed=a.seed, train_steps=a.total_steps)
    policy = wakesteer.Policy.from_file(path)
    print(policy.summary())

    # Evaluate through the runtime: the controllers in the loop, on an unseen reset seed.
    ctrls = [policy.controller(i) for i in range(len(names))]
    obs, _ = env.reset(seed=a.eval_seed)
    steps = a.eval_steps or int(cfg["env"]["reset_interval"])
    r_power, delta, gap, ok = [], [], 0.0, 0
    for _ in range(steps):
        if not env.agents:
            obs, _ = env.reset()
            ctrls = [policy.controller(i) for i in range(len(names))]
        prev = obs
        obs, _, _, _, infos = env.step_policy(ctrls)
        r_power.append(infos[names[0]]["r_power"])
        delta.append(infos[names[0]]["delta_pct"])
        # The runtime's raw action vs the torch actor on the observation it acted on.
        for n, l in zip(names, learners):
            if infos[n]["status"] == "ok":
                with torch.no_grad():
                    mine = torch.tanh(l.actor(torch.from_numpy(prev[n][None]))[0]).item()
                gap = max(gap, abs(mine - infos[n]["action"]))
                ok += 1
    print(f"evaluation through the runtime, seed {a.eval_seed}, {steps} steps: power gain "
          f"{100 * np.mean(r_power):+.3f} %, mean Delta {np.mean(delta):.2f} pp; "
          f"runtime vs torch action: max |diff| {gap:.2e} over {ok} controller steps")
    if a.max_action_gap is not None and not (ok > 0 and gap <= a.max_action_gap):
        raise SystemExit(f"runtime and torch actions differ by {gap:.2e} (> {a.max_action_gap}) or no ok steps")
    return gap


if __name__ == "__main__":
    main()
