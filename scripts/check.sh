#!/usr/bin/env bash
# `make check`, the fast tier for the edit loop (a couple of minutes on a warm cache): the
# lint gates (scripts/lint.sh), then every host crate's unit tests (`--lib`: no integration
# tests, no QEMU, no doc tests, no study; those are `make test`).
# PROFILE=release builds against the release build's dependencies (default dev, as `make test`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/lint.sh
source scripts/libtorch-env.sh
echo "check: cargo test --workspace --lib"
cargo test --profile "${PROFILE:-dev}" --workspace --lib
echo "check: ok"
