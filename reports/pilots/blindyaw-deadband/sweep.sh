#!/usr/bin/env bash
# The blind-yaw pilots' policies re-exported with other yaw dead bands (trainer export
# --yaw-deadband-deg) and evaluated on the study's box and two further unseen boxes; band 1
# is the trained one (the run's own evaluations). Binary and source tree of 1b386e3.
set -euo pipefail
P=/work/studies/pilots-1b386e3
T=$P/bin/trainer
cd /work/studies/src-1b386e3
source scripts/libtorch-env.sh
for r in dmax-20_seed-1 dmax-30_seed-1; do
  for b in 2 3 4; do
    d=$P/deadband/$r-band$b
    mkdir -p $d
    cp $P/study/runs/$r/config.toml $d/
    [ -f $d/policy.bin ] || $T export --run $P/study/runs/$r --yaw-deadband-deg $b --out $d/policy.bin > /dev/null
    for s in 1000 1001 1002; do
      [ -f $d/eval-box$s/summary.toml ] || $T eval --run $d --box-seed $s > /dev/null
    done
  done
done
