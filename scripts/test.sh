#!/usr/bin/env bash
# The README's test command (after `make setup`): the runtime's Cortex-M4F build, the C ABI
# (runtime-ffi, its own workspace: header current, built for the host and the Cortex-M4F,
# its unit tests and clippy), every host test (QEMU equivalence of the Rust and the C
# firmware, the host C program over the C ABI, no-panic link checks, simulator physics,
# loads), the no-panic check binaries once more on their own, and `trainer reproduce` at a
# tiny scale.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/libtorch-env.sh
cargo build --manifest-path runtime-nostd/Cargo.toml --target thumbv7em-none-eabihf
bash scripts/gen-header.sh --check
(cd runtime-ffi && cargo build --release && cargo build --release --target thumbv7em-none-eabihf \
  && cargo test && cargo clippy --all-targets -- -D warnings)
cargo test --workspace
(cd firmware-example && cargo build --release --bin nopanic-check --bin nopanic-check-ffi)
# `trainer reproduce` at 2 % of the paper's lengths, end to end (4 runs, evaluation, static
# reference, report), then once more: the second invocation must train nothing.
study=$(mktemp -d)
cargo run -q -p wakesteer-trainer -- reproduce --scale 0.02 --seeds 1-2 --delta-max 20,none --out "$study"
again=$(cargo run -q -p wakesteer-trainer -- reproduce --scale 0.02 --seeds 1-2 --delta-max 20,none --out "$study")
echo "$again"
grep -q "0 run(s) trained and evaluated, 4 already finished" <<<"$again"
test -s "$study/report.md" && test -s "$study/figures/training.png"
rm -rf "$study"
bash scripts/test-python.sh
