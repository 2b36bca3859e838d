#!/usr/bin/env bash
# Evaluate each study's representative blobs (reports/<study>/policies/dmax-<X>.bin) on the
# seven unseen boxes that box_spread.csv holds (1000-1002, 2000-2003), each through
# `trainer eval` (the runtime, 3000 s, analysis from 1000 s), from a run folder made of the
# study's base config (study.toml) with that Delta_max and the blob.
# Usage: score.sh <trainer binary> <work dir>   (then score.py <work dir> > scores.csv)
set -euo pipefail
trainer=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd) repo=$(cd "$here/../../.." && pwd)
mkdir -p "$work"
for study in paper-reward paper-lagrangian paper-lagrangian-blind-yaw; do
  for d in 10 20 30 none; do
    run="$work/$study/dmax-$d"
    mkdir -p "$run"
    python3 - "$repo/reports/$study/study.toml" "$d" > "$run/config.toml" <<'PY'
import sys, tomllib, re
base = tomllib.load(open(sys.argv[1], "rb"))["base_config"]
d = sys.argv[2]
value = '"none"' if d == "none" else f"{float(d)}"
text, n = re.subn(r"(?m)^delta_max\s*=.*$", f"delta_max = {value}", base)
assert n == 1, "the base config names delta_max once"
print(text)
PY
    cp "$repo/reports/$study/policies/dmax-$d.bin" "$run/policy.bin"
    for box in 1000 1001 1002 2000 2001 2002 2003; do
      [ -f "$run/eval-box$box/summary.toml" ] && continue
      "$trainer" eval --run "$run" --box-seed "$box" > "$run/eval-$box.log" 2>&1
    done
    echo "$study dmax-$d done"
  done
done
