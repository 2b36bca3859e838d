"""Plot wakesteer against DYNAMIKS (front-turbine yaw sweep, mean powers) into
docs/figures/validation_yaw_sweep.png and print a markdown table.
Usage: python plot_validation.py WAKESTEER_CSV DYNAMIKS_CSV OUT_PNG"""
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

def load(p):
    rows = list(csv.DictReader(open(p)))
    return {float(r["yaw0_deg"]): [float(r[f"power_kw_{i}"]) for i in range(3)] for r in rows}

ws, dy = load(sys.argv[1]), load(sys.argv[2])
yaws = sorted(set(ws) & set(dy))
fig, axes = plt.subplots(1, 4, figsize=(16, 4))
for i in range(3):
    ax = axes[i]
    ax.plot(yaws, [dy[y][i] for y in yaws], "o-", label="DYNAMIKS 0.0.7")
    ax.plot(yaws, [ws[y][i] for y in yaws], "s--", label="wakesteer")
    ax.set_title(f"WT{i} mean power"); ax.set_xlabel("front-turbine yaw [deg]"); ax.set_ylabel("kW"); ax.grid(alpha=.3)
ax = axes[3]
ax.plot(yaws, [sum(dy[y]) / sum(dy[0.0]) - 1 for y in yaws], "o-", label="DYNAMIKS 0.0.7")
ax.plot(yaws, [sum(ws[y]) / sum(ws[0.0]) - 1 for y in yaws], "s--", label="wakesteer")
ax.set_title("farm power gain vs yaw 0"); ax.set_xlabel("front-turbine yaw [deg]"); ax.grid(alpha=.3)
axes[0].legend()
fig.tight_layout(); fig.savefig(sys.argv[3], dpi=110)
print("| yaw0 [deg] | WT0 DYN / ws [kW] | WT1 DYN / ws [kW] | WT2 DYN / ws [kW] | farm gain DYN / ws |")
print("|---|---|---|---|---|")
for y in yaws:
    g = [sum(d[y]) / sum(d[0.0]) - 1 for d in (dy, ws)]
    print(f"| {y:+.0f} | " + " | ".join(f"{dy[y][i]:.0f} / {ws[y][i]:.0f}" for i in range(3)) + f" | {100*g[0]:+.1f} % / {100*g[1]:+.1f} % |")
