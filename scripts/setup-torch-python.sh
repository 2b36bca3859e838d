#!/usr/bin/env bash
# A Python in which `import torch` works, for the PyTorch baseline (scripts/bench_sac_pytorch.py)
# that `trainer`'s gemm_rate module runs beside tch. Prints the python's path on its last line.
#
# Why not a plain `pip install torch==2.13.0` in a fresh venv: PyPI's Linux wheel is the CUDA
# build, so that is a second 1.2 GB copy of torch plus triton, cuda-bindings and the rest of its
# declared CUDA dependencies, on top of the libraries below. The libtorch venv
# (scripts/setup-libtorch.sh) already holds that exact wheel, installed --no-deps for tch;
# Python cannot import it as is because torch's `_C` links libtorch_cuda.so, which needs
# cuDNN, cuBLAS, cuFFT, ... at load time even on a CPU-only machine, and torch's __init__
# needs its pure-Python dependencies. So this makes a second venv (default
# ~/.cache/wakesteer/torch-py-venv; override with WAKESTEER_TORCH_PY_VENV) that sees the
# libtorch venv's site-packages through a .pth file (the baseline then runs the very
# libtorch_cpu.so and MKL that tch links) and adds only what the import needs: the
# pure-Python dependencies and the CUDA libraries, at the versions pip resolves for torch
# 2.13.0, all --no-deps. Measured: ~2 GB download, 2.8 GB on disk, 33 s. No GPU is used.
# Idempotent: a second run checks a stamp and takes about a second.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
lib_venv=${WAKESTEER_TORCH_VENV:-$HOME/.cache/wakesteer/torch-venv}
venv=${WAKESTEER_TORCH_PY_VENV:-$HOME/.cache/wakesteer/torch-py-venv}

# torch 2.13.0's declared dependencies as pip resolves them (pip install --dry-run --report,
# 2026-12), less torch, the CUDA runtime and cupti (in the libtorch venv already), setuptools,
# and what the import does not load (triton, cuda-bindings, cuda-pathfinder, nvtx, the
# cuda-toolkit metapackage). cuSOLVER stays: torch's CUDA preload requires it, and without
# it stops before preloading NCCL, NVSHMEM and cuFile, so `import torch` fails.
reqs=(
  typing_extensions==4.16.0 sympy==1.14.0 mpmath==1.3.0 networkx==3.6.1 filelock==4.5.3
  jinja2==3.1.6 markupsafe==3.0.4 fsspec==2026.9.0
  nvidia-cudnn-cu13==9.20.0.48 nvidia-cublas==13.1.1.3 nvidia-cufft==12.0.0.61
  nvidia-cufile==1.15.1.6 nvidia-curand==10.4.0.35 nvidia-cusparse==12.6.3.3 nvidia-cusolver==12.0.4.66
  nvidia-nvjitlink==13.5.79 nvidia-cuda-nvrtc==13.0.88 nvidia-cusparselt-cu13==0.8.1
  nvidia-nccl-cu13==2.29.7 nvidia-nvshmem-cu13==3.4.5
)
stamp="$venv/.wakesteer-torch-python"
want="${reqs[*]} lib_venv=$lib_venv"

if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  "$here/setup-libtorch.sh" >/dev/null
  echo "setup-torch-python: installing torch's import dependencies (~2 GB download, 2.8 GB on disk) into $venv" >&2
  # The libtorch venv's interpreter, so the minor version matches the cp311 torch wheel.
  "$lib_venv/bin/python" -m venv "$venv"
  "$venv/bin/pip" install -q --no-cache-dir --no-deps "${reqs[@]}"
  lib_site=$("$lib_venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  # Appended to sys.path after this venv's own site-packages: torch and the CUDA runtime.
  echo "$lib_site" >"$site/zz-wakesteer-libtorch.pth"
  "$venv/bin/python" -c 'import torch; assert torch.__version__.startswith("2.13.0"), torch.__version__'
  echo "$want" >"$stamp"
fi
echo "$venv/bin/python"
