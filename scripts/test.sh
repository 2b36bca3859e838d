#!/usr/bin/env bash
# The README's test command (after `make setup`): the runtime's Cortex-M4F build, every
# host test (QEMU equivalence, no-panic link check, simulator physics, loads), and the
# no-panic check binary once more on its own.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/libtorch-env.sh
cargo build --manifest-path runtime-nostd/Cargo.toml --target thumbv7em-none-eabihf
cargo test --workspace
(cd firmware-example && cargo build --release --bin nopanic-check)
