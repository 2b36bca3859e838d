"""Tabulate score.sh's evaluations and box_spread.csv's static settings on the same seven
unseen boxes: python3 score.py <work dir> > scores.md (scores.csv is written beside it)."""
import csv, os, sys, tomllib
from statistics import mean

work = sys.argv[1]
here = os.path.dirname(os.path.abspath(__file__))
boxes = [1000, 1001, 1002, 2000, 2001, 2002, 2003]
limits = {"10": 10.0, "20": 20.0, "30": 30.0, "none": None}
studies = ["paper-reward", "paper-lagrangian", "paper-lagrangian-blind-yaw"]

rows = []
for study in studies:
    for d, lim in limits.items():
        for b in boxes:
            s = tomllib.load(open(f"{work}/{study}/dmax-{d}/eval-box{b}/summary.toml", "rb"))
            yaw_ok = all(t["agents_within_limits"] for t in s["yaw"]["turbines"])
            busiest = max(t["agents"]["travel_deg_per_h"] for t in s["yaw"]["turbines"])
            rows.append(dict(study=study, delta_max=d, box_seed=b, power_gain=s["power_gain"],
                             delta_rainflow_pct=s["rainflow"]["delta_pct_mean"],
                             within_region=s["rainflow"]["within_limit"], yaw_caps=yaw_ok,
                             busiest_travel_deg_per_h=busiest))
with open(os.path.join(here, "scores.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)

static = {}
for r in csv.DictReader(open(os.path.join(here, "box_spread.csv"))):
    static[(float(r["yaw0_deg"]), float(r["yaw1_deg"]), int(r["box_seed"]))] = (
        float(r["power_gain"]), float(r["delta_rainflow_pct"]))
picks = {"10": (5.0, -21.0), "20": (7.0, -21.0), "30": (30.0, -30.0)}

print("| Delta_max | what | box 1000: gain, Delta | seven boxes: mean gain | boxes with mean Delta within | boxes within over >= 95 % of the region | boxes within the yaw caps |")
print("|---|---|---|---|---|---|---|")
for d, lim in limits.items():
    if d in picks:
        y = picks[d]
        g = [static[(y[0], y[1], b)][0] for b in boxes]
        dl = [static[(y[0], y[1], b)][1] for b in boxes]
        print(f"| {d} pp | best static on box 1000, ({y[0]:+.0f}, {y[1]:+.0f}) deg | {100*g[0]:+.2f} %, {dl[0]:+.1f} pp "
              f"| {100*mean(g):+.2f} % | {sum(x <= lim for x in dl)} of 7 | - | - |")
    for study in studies:
        rs = [r for r in rows if r["study"] == study and r["delta_max"] == d]
        g = [r["power_gain"] for r in rs]
        b0 = rs[0]
        lim_txt = "-" if lim is None else f"{sum(r['delta_rainflow_pct'] <= lim for r in rs)} of 7"
        reg_txt = "-" if lim is None else f"{sum(r['within_region'] >= 0.95 for r in rs)} of 7"
        print(f"| {d if lim is None else d + ' pp'} | `{study}` representative | {100*b0['power_gain']:+.2f} %, {b0['delta_rainflow_pct']:+.1f} pp "
              f"| {100*mean(g):+.2f} % | {lim_txt} | {reg_txt} | {sum(r['yaw_caps'] for r in rs)} of 7 |")
