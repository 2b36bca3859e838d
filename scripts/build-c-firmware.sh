#!/usr/bin/env bash
# Builds the C firmware (firmware-example/c/) for QEMU mps2-an386 (Cortex-M4F): the C ABI as
# a staticlib for thumbv7em-none-eabihf (runtime-ffi, release), then arm-none-eabi-gcc
# links it with the C start-up, semihosting and main, the policy blob and the SCADA trace
# embedded. Writes OUTDIR/firmware-c.elf (replays the trace) and OUTDIR/count-c.elf (the
# measurement build, scripts/measure-firmware.sh).
#   usage: scripts/build-c-firmware.sh POLICY TRACE OUTDIR
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
policy=$(realpath "$1"); trace=$(realpath "$2"); out=$3
mkdir -p "$out"
(cd "$root/runtime-ffi" && cargo build -q --release --target thumbv7em-none-eabihf)
lib="$root/runtime-ffi/target/thumbv7em-none-eabihf/release/libwakesteer.a"
src="$root/firmware-example/c"
# The Rust library's ABI: Cortex-M4 with single-precision FPU, hard-float calling convention.
cflags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -g -std=c99
  -Wall -Wextra -Werror -ffunction-sections -fdata-sections -I"$root/runtime-ffi/include")
# No OS, so no executable-stack notes to warn about.
ldflags=(-nostartfiles -T "$src/link.ld" -Wl,--gc-sections -Wl,--no-warn-execstack
  --specs=nano.specs --specs=nosys.specs)
blobs="$out/blobs.o"
arm-none-eabi-gcc "${cflags[@]}" -c "$src/blobs.S" -o "$blobs" \
  -DWAKESTEER_POLICY_PATH="\"$policy\"" -DWAKESTEER_TRACE_PATH="\"$trace\""
for prog in main:firmware-c count:count-c; do
  arm-none-eabi-gcc "${cflags[@]}" "${ldflags[@]}" "$src/startup.c" "$src/semihosting.c" \
    "$src/${prog%%:*}.c" "$blobs" "$lib" -lm -o "$out/${prog##*:}.elf"
done
