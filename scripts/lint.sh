#!/usr/bin/env bash
# The gates CI runs before the slow tests (`.ci/run`), also `make lint` and the first part of
# `make check`: rustfmt, clippy and rustdoc, failing on any diff or warning.
#   rustfmt: the host workspace, firmware-example/ and python/ (their own workspaces)
#   clippy:  the host workspace, all targets; runtime-nostd for thumbv7em-none-eabihf (its
#            no_std build); firmware-example/ (python/ is not linted here: it needs a Python
#            build environment)
#   rustdoc: the host workspace, --no-deps
# PROFILE=release lints against the release build's dependencies (default dev, the profile
# `make test` builds, so on CI the build scripts run once for both).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/libtorch-env.sh
profile=${PROFILE:-dev}
step() {
  echo "lint: $*"
  "$@"
}
step cargo fmt --all --check
step cargo fmt --manifest-path firmware-example/Cargo.toml --all --check
step cargo fmt --manifest-path python/Cargo.toml --all --check
step cargo clippy --profile "$profile" --workspace --all-targets -- -D warnings
step cargo clippy --profile "$profile" --manifest-path runtime-nostd/Cargo.toml \
  --target thumbv7em-none-eabihf -- -D warnings
# From inside the folder: its .cargo/config.toml sets the thumbv7em target.
(cd firmware-example && step cargo clippy -- -D warnings)
step env RUSTDOCFLAGS="-D warnings" cargo doc --profile "$profile" --workspace --no-deps
echo "lint: ok"
