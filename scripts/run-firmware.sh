#!/usr/bin/env bash
# Build the Cortex-M4F firmware with a policy blob and a SCADA trace embedded and run it under
# QEMU (mps2-an386, semihosting); the commands it prints go to OUT.
#   usage: scripts/run-firmware.sh POLICY TRACE OUT     (exit status: the firmware's)
set -euo pipefail
cd "$(dirname "$0")/.."
policy=$(realpath "$1"); trace=$(realpath "$2"); out=$3
(cd firmware-example && WAKESTEER_POLICY="$policy" WAKESTEER_TRACE="$trace" \
  cargo build -q --release --bin firmware)
timeout 300 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial null \
  -semihosting-config enable=on,target=native \
  -kernel firmware-example/target/thumbv7em-none-eabihf/release/firmware > "$out"
