"""The Rust trainer and the single-file PyTorch I-SAC (`isac.py`) on the same config and
seed, side by side: mean r_power per bin of environment steps from each run's own log
(`metrics.csv` of `trainer train`, `curve.csv` of `isac.py`), drawn into one figure, and
the table printed as Markdown.

    trainer train --config configs/quick.toml --seed 1 --out runs/quick-s1
    python examples/python/isac.py --config configs/quick.toml --seed 1 --out out/isac-py
    python examples/python/side_by_side.py --rust runs/quick-s1 --python out/isac-py \\
        --out docs/figures/isac_side_by_side.png

Both logs count cumulative environment steps (the trainer's summed over its parallel
environments), so a bin holds the same amount of experience in both.
"""

import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def binned(rows, step_key, value_key, width):
    """Mean of `value_key` per bin of `width` steps: [(bin end, mean)]."""
    sums = {}
    for r in rows:
        step = int(float(r[step_key]))
        k = (step - 1) // width
        s, n = sums.get(k, (0.0, 0))
        sums[k] = (s + float(r[value_key]), n + 1)
    return [((k + 1) * width, s / n) for k, (s, n) in sorted(sums.items())]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rust", required=True, help="trainer run folder (metrics.csv)")
    p.add_argument("--python", required=True, help="isac.py output folder (curve.csv)")
    p.add_argument("--bin", type=int, default=400, help="environment steps per bin")
    p.add_argument("--out", default="side_by_side.png")
    a = p.parse_args()
    with open(os.path.join(a.rust, "metrics.csv")) as f:
        rust = binned(list(csv.DictReader(f)), "step", "r_power", a.bin)
    # curve.csv: one row per 100 steps with the mean r_power over them.
    with open(os.path.join(a.python, "curve.csv")) as f:
        py = binned(list(csv.DictReader(f)), "step", "mean_r_power", a.bin)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot([s for s, _ in rust], [100 * v for _, v in rust], "o-", label="wakesteer trainer (Rust, tch)")
    ax.plot([s for s, _ in py], [100 * v for _, v in py], "s-", label="isac.py (PyTorch)")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"mean r_power per {a.bin} steps, %")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    py_at = dict(py)
    print("| steps | trainer r_power | isac.py r_power |\n|---|---|---|")
    for s, v in rust:
        other = py_at.get(s)
        print(f"| {s} | {100 * v:+.2f} % | " + (f"{100 * other:+.2f} % |" if other is not None else "- |"))
    print(f"\nwrote {a.out}")


if __name__ == "__main__":
    main()
