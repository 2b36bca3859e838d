#!/usr/bin/env bash
# Deployment dead-band sweep: each finished run's policy re-exported with another yaw dead band
# (trainer export --yaw-deadband-deg), evaluated on the study's box and two further unseen boxes.
set -euo pipefail
T=/work/main/target/release/trainer
cd /work/studies/src-20a473b
source scripts/libtorch-env.sh
for r in "$@"; do
  for b in 1 2 3 4 6; do
    d=/work/studies/deadband/$r-band$b
    mkdir -p $d
    cp /work/studies/paper-lagrangian/runs/$r/config.toml $d/
    $T export --run /work/studies/paper-lagrangian/runs/$r --yaw-deadband-deg $b --out $d/policy.bin > /dev/null
    for s in 1000 1001 1002; do
      [ -f $d/eval-box$s/summary.toml ] || $T eval --run $d --box-seed $s > /dev/null
    done
  done
done
