#!/usr/bin/env bash
# Same-seed reference outputs of the release build, for checking that a restructuring changed
# no bits: run it on the build before and after, then `cmp` the two folders' files (every
# `sim run` CSV, the fixed-seed configs/quick.toml run's blob, metrics.csv without its
# env_steps_per_s column, config.toml, both `trainer eval` summaries and time series, the
# rollout, the exported and synthetic blobs, the trace; summary.md differs only in the run
# path on its first line). About 15 minutes on 2 shared cores. docs/measurements.md has the
# last check.
#   usage: scripts/reference-outputs.sh REPO OUTDIR   (REPO with target/release/{sim,trainer} built)
set -euo pipefail
repo=$1; out=$2
cd "$repo"
source scripts/libtorch-env.sh
T=target/release/trainer; S=target/release/sim
mkdir -p "$out"
# sim run: the default row (small box), a layout preset with wd and other wake models, loads+surrogate, a CSV layout
$S boxes --count 1 --seed 5 --grid 1024,32,32 --spacing 4,4,4 --out "$out/boxes" > "$out/boxes.log"
$S run --duration 300 --grid 1024,32,32 --spacing 4,4,4 --seed 3 --cache "$out/cache" --out "$out/sim-row.csv" > "$out/sim-row.log"
$S run --duration 200 --layout grid2x2 --wd 250 --deflection jimenez --superposition squared --grid 1024,32,32 --spacing 4,4,4 --seed 4 --cache "$out/cache" --out "$out/sim-grid.csv" > "$out/sim-grid.log"
$S run --duration 700 --yaw 20,10,0 --start-yawed --loads --surrogate sim/data/del_surrogate.bin --grid 1024,32,32 --spacing 4,4,4 --seed 3 --cache "$out/cache" --out "$out/sim-loads.csv" > "$out/sim-loads.log"
printf 'x_m,y_m\n0,0\n560,30\n1120,-20\n' > "$out/layout.csv"
$S run --duration 200 --layout "$out/layout.csv" --wd 280 --yaw 15 --box "$(ls "$out"/boxes/*.wsbox | head -n1)" --out "$out/sim-csvlayout.csv" > "$out/sim-csvlayout.log"
# trainer: the fixed-seed quick run, its blob, export, eval on a generated and on a given box, a rollout
$T train --config configs/quick.toml --seed 1 --out "$out/quick" > "$out/train.log"
$T export --run "$out/quick" --out "$out/policy.bin" > "$out/export.log"
$T eval --run "$out/quick" --duration 1200 --analysis-from 400 > "$out/eval.log"
$T eval --run "$out/quick" --box "$(ls "$out"/boxes/*.wsbox | head -n1)" --duration 600 --analysis-from 200 > "$out/eval-box.log"
python3 -c "
import random; random.seed(2)
print('\n'.join(','.join(f'{random.uniform(-1,1):.4f}' for _ in range(3)) for _ in range(40)))" > "$out/actions.csv"
$T rollout --config configs/quick.toml --seed 3 --actions "$out/actions.csv" --out "$out/rollout.csv"
$T export --synthetic --seed 1 --out "$out/synthetic.bin" > /dev/null
$T scada-trace --seed 7 --samples 600 --out "$out/trace.bin" > /dev/null
echo done > "$out/DONE"
