#!/usr/bin/env bash
# The Python package's tests: build and install `wakesteer` (python/, PyO3 + maturin, no
# libtorch) with PyTorch from PyPI into a virtual environment outside the repository
# (default ~/.cache/wakesteer/python-test-venv, kept between runs; WAKESTEER_VENV to change),
# run its pytest suite (PettingZoo's and Gymnasium's API checks, bit-for-bit equality with
# the trainer's environment, the bad-input rules, export layouts, the 1,000-load memory
# test, pickling, the vector env, SB3, the ROSCO farm controller end to end against three
# ROSCO turbines: python/tests/test_rosco_e2e.py, set up by scripts/setup-rosco.sh, which
# `make test` runs first; required here, WAKESTEER_REQUIRE_ROSCO=1), smoke runs of the single-file PyTorch I-SAC
# (examples/python/isac.py) and of SB3's SAC on the per-turbine wrapper
# (examples/python/sb3_sac.py): each trains a few hundred steps, exports from its torch
# modules, loads the blob and evaluates it with the runtime in the loop (the runtime's
# actions must be torch's); and run the torch-trained blob in the Cortex-M4F firmware under
# QEMU.
#
# torch: PyPI's Linux wheel (the CUDA build, ~3 GB with its nvidia-* dependencies; it runs
# on CPU here). Installed once (about 3 minutes on this machine); later runs find it and
# skip the download. WAKESTEER_TORCH_INDEX=https://download.pytorch.org/whl/cpu installs
# the small CPU-only wheel instead.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
venv=${WAKESTEER_VENV:-$HOME/.cache/wakesteer/python-test-venv}
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
if ! "$venv/bin/python" -c 'import torch' 2>/dev/null; then
  echo "test-python: installing torch from ${WAKESTEER_TORCH_INDEX:-PyPI} into $venv (once)" >&2
  t0=$SECONDS
  "$venv/bin/pip" install -q --upgrade pip
  "$venv/bin/pip" install -q ${WAKESTEER_TORCH_INDEX:+--index-url "$WAKESTEER_TORCH_INDEX"} torch
  echo "test-python: torch installed in $((SECONDS - t0)) s" >&2
fi
"$venv/bin/pip" install -q "$repo/python[test,torch,sb3,rosco]"
source scripts/libtorch-env.sh
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} cargo build --release -q -p wakesteer-trainer --bin trainer
export WAKESTEER_TRAINER="$repo/target/release/trainer"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Boxes of the tests and the smoke run in the temporary folder, not the user's cache.
export WAKESTEER_BOX_CACHE="$out/boxes"
(cd python && WAKESTEER_REQUIRE_ROSCO=1 "$venv/bin/pytest" -q tests)
# The PyTorch I-SAC, a few hundred steps on the tests' small config: trained, exported from
# its nn.Modules, loaded back and evaluated through the runtime, whose actions must be
# torch's (within float rounding).
"$venv/bin/python" examples/python/isac.py --config python/tests/small.toml --seed 1 \
  --total-steps 300 --learning-starts 100 --batch-size 32 --hidden 32 \
  --out "$out/isac" --max-action-gap 1e-5 | tail -n 1
"$WAKESTEER_TRAINER" inspect "$out/isac/policy.bin" | grep -q "CRC ok"
# The same for a Stable-Baselines3 user: SAC on the per-turbine wrapper, export_sb3.
"$venv/bin/python" examples/python/sb3_sac.py --config python/tests/small.toml --seed 1 \
  --steps 300 --learning-starts 100 --batch-size 32 --hidden 32 \
  --out "$out/sb3" --max-action-gap 1e-5 | tail -n 1
"$WAKESTEER_TRAINER" inspect "$out/sb3/policy.bin" | grep -q "CRC ok"
# The torch-trained blob in the firmware.
"$WAKESTEER_TRAINER" scada-trace --seed 7 --samples 600 --out "$out/trace.bin"
set +e
bash scripts/run-firmware.sh "$out/isac/policy.bin" "$out/trace.bin" "$out/commands.txt"
code=$?
set -e
grep -q "^C " "$out/commands.txt"
echo "torch-trained blob in the firmware: exit code $code, $(grep -c '^C ' "$out/commands.txt") commands"
test "$code" -eq 0
