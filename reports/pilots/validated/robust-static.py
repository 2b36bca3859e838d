"""The robust deployable static reference from `per_box.csv` (env/examples/robust_static.rs):
per limit, the static setting with the highest mean gain over a set of boxes (never the
study's) among those whose mean rainflow Delta is within the limit on every box of the set
("every box"), or on the set's mean ("mean"), then its gain and Delta on the study's box
(seed 1000), against the best static setting of the study's box itself (the upper reference
of issue 18). Usage: python3 robust-static.py per_box.csv"""
import csv, sys
from collections import defaultdict

rows = list(csv.DictReader(open(sys.argv[1])))
by = defaultdict(dict)
for r in rows:
    by[int(r["box_seed"])][(float(r["yaw0_deg"]), float(r["yaw1_deg"]))] = (
        float(r["power_gain"]), float(r["delta_rainflow_pct"]))
study = by[1000]
sets = {"training boxes 1-3": [1, 2, 3], "validation boxes 2000-2003": [2000, 2001, 2002, 2003],
        "all seven": [1, 2, 3, 2000, 2001, 2002, 2003]}
print("| limit | boxes | rule | setting (WT0, WT1) | on those boxes: mean gain | study's box: gain | study's box: Delta | of the best static there |")
print("|---|---|---|---|---|---|---|---|")
for limit in [10.0, 20.0, 30.0]:
    best_study = max(g for g, d in study.values() if d <= limit)
    for name, boxes in sets.items():
        if not all(b in by for b in boxes):
            continue
        keys = [k for k in study if all(k in by[b] for b in boxes)]
        for rule in ["mean", "every box"]:
            def ok(k):
                ds = [by[b][k][1] for b in boxes]
                return (sum(ds) / len(ds) <= limit) if rule == "mean" else max(ds) <= limit
            feas = [k for k in keys if ok(k)]
            if not feas:
                print(f"| {limit:.0f} pp | {name} | {rule} | none | - | - | - | - |")
                continue
            k = max(feas, key=lambda k: sum(by[b][k][0] for b in boxes))
            g = sum(by[b][k][0] for b in boxes) / len(boxes)
            sg, sd = study[k]
            print(f"| {limit:.0f} pp | {name} | {rule} | ({k[0]:+.0f}, {k[1]:+.0f}) deg | {100*g:+.2f} % | "
                  f"{100*sg:+.2f} % | {sd:+.1f} pp{'' if sd <= limit else ' (over)'} | "
                  f"{f'{100*sg/best_study:.0f} %' if sd <= limit else '- (over the limit)'} |")
    print(f"| {limit:.0f} pp | the study's box itself | mean | - | - | {100*best_study:+.2f} % | - | 100 % |")
