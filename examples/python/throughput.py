"""Environment steps per second of wakesteer's Python environments on a config (default:
the paper's case), measured in one run: one ParallelEnv, then VectorEnv(n) stepping n
environments (the calling thread and persistent Rust worker threads), interleaved in
rounds so that a change in the machine's load hits both alike. One environment step is
one 10 s control interval of the agents' farm and the greedy baseline farm (ten 1 s flow
steps each, sensors, DEL surrogate).

    python examples/python/throughput.py [--config configs/paper.toml] [--steps 400] [--n 2]
        [--rounds 3] [--min-ratio 1.7]

Prints each round and the median ratio VectorEnv(n) / ParallelEnv; with --min-ratio, exits 1
if the median is below it. DYNAMIKS is not installed on this machine, so no side-by-side
figure for it is printed."""

import argparse
import os
import statistics
import time

import numpy as np

import wakesteer


def parallel_rate(env, steps, rng):
    t0 = time.perf_counter()
    for _ in range(steps):
        if not env.agents:
            env.reset()
        env.step({ag: rng.uniform(-1, 1, 1).astype(np.float32) for ag in env.possible_agents})
    return steps / (time.perf_counter() - t0)


def vector_rate(v, steps, rng):
    k = max(1, steps // v.num_envs)
    t0 = time.perf_counter()
    for _ in range(k):
        v.step(rng.uniform(-1, 1, (v.num_envs, v.n_agents)).astype(np.float32))
    return k * v.num_envs / (time.perf_counter() - t0)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--config", default="configs/paper.toml")
    p.add_argument("--steps", type=int, default=400, help="environment steps per measurement")
    p.add_argument("--n", type=int, default=2)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--min-ratio", type=float, default=None)
    a = p.parse_args()
    rng = np.random.default_rng(0)
    env = wakesteer.ParallelEnv(a.config)
    v = wakesteer.VectorEnv(a.n, a.config, seed=0)
    env.reset(seed=0)  # spin-up of the developed flow, not timed
    print(f"{a.config}: {os.cpu_count()} CPUs, VectorEnv({a.n}) on {v.threads} threads, "
          f"box cache {env.box_cache}")
    ratios = []
    for r in range(a.rounds):
        single = parallel_rate(env, a.steps, rng)
        vec = vector_rate(v, a.steps, rng)
        ratios.append(vec / single)
        print(f"round {r + 1}: ParallelEnv {single:.0f} env steps/s; VectorEnv({a.n}) {vec:.0f} env steps/s; "
              f"ratio {vec / single:.2f}")
    med = statistics.median(ratios)
    print(f"median ratio VectorEnv({a.n}) / ParallelEnv: {med:.2f}")
    try:
        import dynamiks  # noqa: F401
        print("DYNAMIKS is installed, but the side-by-side loop is not written yet")
    except ImportError:
        print("DYNAMIKS not installed: no side-by-side figure")
    if a.min_ratio is not None and med < a.min_ratio:
        raise SystemExit(f"median ratio {med:.2f} < {a.min_ratio}")


if __name__ == "__main__":
    main()
