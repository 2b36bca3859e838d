# Source this to build and run the tch-linked crates: `source scripts/libtorch-env.sh`.
# Keeps the variables torch-sys watches identical everywhere (a change rebuilds its C++).
_venv=${WAKESTEER_TORCH_VENV:-$HOME/.cache/wakesteer/torch-venv}
export LIBTORCH="$(ls -d "$_venv"/lib/python3*/site-packages/torch | head -n 1)"
export LIBTORCH_CXX11_ABI=1
unset LIBTORCH_USE_PYTORCH
export LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
unset _venv
