#!/usr/bin/env bash
# Installs libtorch for tch 0.26 from PyPI's torch 2.13.0 wheel into a venv outside the repo
# (default ~/.cache/wakesteer/torch-venv; override with WAKESTEER_TORCH_VENV), with only the
# two CUDA runtime wheels libtorch_cpu needs to load (no GPU is used). Idempotent: a second run
# takes a second. Prints the environment to export; `source scripts/libtorch-env.sh` sets it.
set -euo pipefail
venv=${WAKESTEER_TORCH_VENV:-$HOME/.cache/wakesteer/torch-venv}
torch_dir="$venv/lib/python3.11/site-packages/torch"
if [ ! -f "$torch_dir/lib/libtorch_cpu.so" ]; then
  echo "setup-libtorch: installing torch==2.13.0 (CPU use; ~540 MB download) into $venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --no-deps torch==2.13.0 nvidia-cuda-runtime==13.0.96 nvidia-cuda-cupti==13.0.85
fi
py_site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "LIBTORCH=$py_site/torch"
