"""Figures for docs/loads.md from `sim loads-case` sweeps and the surrogate's held-out cases.
Usage: python plot_loads.py SWEEP_DIR HOLDOUT_CSV OUT_DIR"""
import csv, sys
from collections import defaultdict
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sweep, holdout, out = sys.argv[1:4]

def mean_by(path, key):
    acc = defaultdict(list)
    for r in csv.DictReader(open(f"{sweep}/{path}")):
        acc[float(r[key])].append(float(r["del_knm"]))
    xs = sorted(acc)
    return xs, [sum(acc[x]) / len(acc[x]) for x in xs]

fig, ax = plt.subplots(1, 3, figsize=(15, 4))
x, y = mean_by("ws.csv", "ws_ms"); ax[0].plot(x, y, "o-"); ax[0].set_xlabel("wind speed [m/s]"); ax[0].set_title("free stream, TI 6 %, yaw 0")
x, y = mean_by("ti.csv", "ti"); ax[1].plot([100 * v for v in x], y, "o-"); ax[1].set_xlabel("TI [%]"); ax[1].set_title("free stream, 10 m/s, yaw 0")
for f, lab in [("yaw_free.csv", "unwaked"), ("yaw_waked.csv", "waked: upstream rotor at 6 D, +0.5 D lateral")]:
    x, y = mean_by(f, "yaw_deg"); ax[2].plot(x, y, "o-", label=lab)
ax[2].set_xlabel("yaw offset of the turbine [deg]"); ax[2].set_title("10 m/s, TI 6 %"); ax[2].legend()
for a in ax:
    a.set_ylabel("blade-root flapwise DEL [kNm] (m=10, 600 s)"); a.grid(alpha=.3)
fig.tight_layout(); fig.savefig(f"{out}/loads_model_sweeps.png", dpi=110)

rows = list(csv.DictReader(open(holdout)))
fig, ax = plt.subplots(figsize=(5, 5))
for w, lab in [("0", "free"), ("1", "waked")]:
    sel = [r for r in rows if r["waked"] == w]
    ax.plot([float(r["del_knm"]) for r in sel], [float(r["pred_knm"]) for r in sel], "o", label=lab)
lim = [0, max(float(r["del_knm"]) for r in rows) * 1.1]
ax.plot(lim, lim, "k--", lw=1); ax.set_xlim(lim); ax.set_ylim(lim)
ax.set_xlabel("load model DEL [kNm]"); ax.set_ylabel("surrogate DEL [kNm]"); ax.set_title("held-out load cases"); ax.legend(); ax.grid(alpha=.3)
fig.tight_layout(); fig.savefig(f"{out}/loads_surrogate_holdout.png", dpi=110)
for f in ["ws.csv", "ti.csv", "yaw_free.csv", "yaw_waked.csv"]:
    k = {"ws.csv": "ws_ms", "ti.csv": "ti"}.get(f, "yaw_deg")
    x, y = mean_by(f, k)
    print(f, " ".join(f"{a:g}:{b:.0f}" for a, b in zip(x, y)))
