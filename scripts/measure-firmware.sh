#!/usr/bin/env bash
# Measures the runtime on the Cortex-M4F under QEMU: instructions of one Controller::step
# (exec trace between two marker functions, one instruction per translation block), stack
# use of that step (stack painting), struct sizes, and flash/RAM of the firmware ELF.
# Usage: scripts/measure-firmware.sh [policy.bin]   (default: synthetic paper-sized, seed 1)
set -euo pipefail
source "$(dirname "$0")/libtorch-env.sh"
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
policy=${1:-$work/policy.bin}
if [ -z "${1:-}" ]; then
  cargo run -q --release -p wakesteer-trainer -- export --synthetic --seed 1 --out "$policy" >/dev/null
fi
cargo run -q --release -p wakesteer-trainer -- scada-trace --out "$work/trace.bin" >/dev/null
fw="$root/firmware-example"
(cd "$fw" && WAKESTEER_POLICY="$policy" WAKESTEER_TRACE="$work/trace.bin" cargo build -q --release --bins)
elf_dir="$fw/target/thumbv7em-none-eabihf/release"
addr() {
  local v
  v=$(arm-none-eabi-nm "$elf_dir/count" | awk -v s="$1" '$3 == s {print $1}')
  printf "%08x" $(( 0x$v & ~1 ))  # Thumb symbols carry bit 0; the trace shows the even PC
}
begin=$(addr wakesteer_mark_begin); end=$(addr wakesteer_mark_end)
mkfifo "$work/exec.fifo"
# awk reads the whole trace (never exits early, so QEMU never writes into a closed pipe) and
# counts the instructions from the begin marker up to the end marker.
awk -v b="$begin" -v e="$end" 'done {next} index($0, "/" b "/") {on=1} on && index($0, "/" e "/") {print n > "'"$work/count.txt"'"; done=1; next} on {n++}' \
  < "$work/exec.fifo" &
awk_pid=$!
qemu_out=$(timeout 600 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial null \
  -semihosting-config enable=on,target=native -singlestep -d exec,nochain -D "$work/exec.fifo" -kernel "$elf_dir/count")
wait $awk_pid
insns=$(cat "$work/count.txt")
stack=$(echo "$qemu_out" | awk '/^STACK/ {print $2}')
sizes=$(echo "$qemu_out" | awk '/^SIZES/')
macs=$(echo "$sizes" | awk '{print $7}')
echo "## Cortex-M4F (QEMU mps2-an386) measurements"
echo "instructions per Controller::step: $insns"
echo "actor multiply-accumulates:         $macs"
awk -v i="$insns" -v m="$macs" 'BEGIN { printf "instructions per MAC:               %.3f\n", i / m }'
echo "stack used by one step:             $stack bytes"
echo "size_of Policy / Controller:        $(echo "$sizes" | awk '{print $3 " / " $5}') bytes"
echo "firmware ELF sections (arm-none-eabi-size -A):"
arm-none-eabi-size -A "$elf_dir/firmware" | awk '$1 ~ /^\.(vector_table|text|rodata|data|bss|uninit)$/ {printf "  %-14s %8d\n", $1, $2}'
