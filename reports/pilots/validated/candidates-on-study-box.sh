#!/bin/bash
# How the pilot's table of candidates was made: every validation candidate of a run
# (snapshots, last, best probe) evaluated on the study's box too (seed 1000), with the same
# protocol as the validation boxes, so the choice on boxes 2000-2003 can be compared with
# what each candidate does on the unseen study box. Usage: candidates-on-study-box.sh
# <trainer binary> <run folder>...  (two evaluations at a time)
set -euo pipefail
bin=$1; shift
for run in "$@"; do
  for c in "$run"/candidates/*.bin "$run"/last_policy.bin "$run"/best_policy.bin; do
    [ -f "$c" ] && echo "$run $c"
  done
done | xargs -P 2 -L 1 bash -c '"$0" eval --run "$1" --policy "$2" --box-seed 1000 > /dev/null' "$bin"
# One line per run and candidate: validation mean gain and worst-box within, study-box gain
# and within (rainflow).
python3 - "$@" <<'PY'
import csv, sys, tomllib, pathlib
print("run,candidate,validation_gain,validation_within_min,chosen,study_gain,study_within_rainflow,study_delta_rainflow_pct")
for run in map(pathlib.Path, sys.argv[1:]):
    rows = list(csv.DictReader(open(run / "validation.csv")))
    names = dict.fromkeys(r["candidate"] for r in rows)
    for n in names:
        rs = [r for r in rows if r["candidate"] == n]
        gain = sum(float(r["power_gain"]) for r in rs) / len(rs)
        within = min(float(r["within_rainflow"]) for r in rs)
        stem = {"last": "last_policy", "best_probe": "best_policy"}.get(n, n)
        s = tomllib.load(open(run / f"eval-box1000-{stem}" / "summary.toml", "rb"))
        print(f"{run.name},{n},{gain:.6f},{within:.4f},{rs[0]['chosen']},{s['power_gain']:.6f},"
              f"{s['rainflow']['within_limit']:.4f},{s['rainflow']['delta_pct_mean']:.3f}")
PY
