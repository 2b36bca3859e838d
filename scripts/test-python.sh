#!/usr/bin/env bash
# The Python package's tests: build and install `wakesteer` (python/, PyO3 + maturin, no
# libtorch) into a virtual environment outside the repository, run its pytest suite
# (PettingZoo's and Gymnasium's API checks, bit-for-bit equality with the trainer's
# environment, blobs from Python weights), and run a blob exported from Python weights in
# the Cortex-M4F firmware under QEMU.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
venv=${WAKESTEER_VENV:-${TMPDIR:-/tmp}/wakesteer-venv}
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
"$venv/bin/pip" install -q "$repo/python[test]"
source scripts/libtorch-env.sh
cargo build -q -p wakesteer-trainer
export WAKESTEER_TRAINER="$repo/target/debug/trainer"
(cd python && "$venv/bin/pytest" -q tests)
# A blob from NumPy weights, through the firmware.
out=$(mktemp -d)
"$venv/bin/python" - "$out/py.bin" "$repo/configs/paper.toml" <<'PY'
import sys
import numpy as np
import wakesteer
rng = np.random.default_rng(3)
def actor(h=32):
    return [(rng.normal(0, 0.3, (h, 6)), np.zeros(h), "relu"),
            (rng.normal(0, 0.3, (h, h)), np.zeros(h), "relu"),
            (rng.normal(0, 0.3, (1, h)), np.zeros(1), "tanh")]
wakesteer.export({t: actor() for t in range(3)}, sys.argv[2], path=sys.argv[1])
PY
"$WAKESTEER_TRAINER" inspect "$out/py.bin" >/dev/null
"$WAKESTEER_TRAINER" scada-trace --seed 7 --samples 600 --out "$out/trace.bin"
set +e
bash scripts/run-firmware.sh "$out/py.bin" "$out/trace.bin" "$out/commands.txt"
code=$?
set -e
grep -q "^C " "$out/commands.txt"
echo "python-exported blob in the firmware: exit code $code, $(grep -c '^C ' "$out/commands.txt") commands"
test "$code" -eq 0
rm -rf "$out"
