#!/usr/bin/env bash
# Measures the runtime on the Cortex-M4F under QEMU, for the Rust firmware and for the C
# firmware over the C ABI (firmware-example/c/, libwakesteer.a): instructions of one control
# step (exec trace between two marker functions, one instruction per translation block:
# `Controller::step` in Rust, `wakesteer_controller_step` in C), stack use of that step
# (stack painting), struct sizes, and flash/RAM of both firmware ELFs (same blob and trace).
# Usage: scripts/measure-firmware.sh [policy.bin]   (default: synthetic paper-sized, seed 1)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The synthetic policy and the fault trace, the bytes `trainer export --synthetic --seed 1`
# and `trainer scada-trace` write, without building the trainer (libtorch).
cargo run -q --manifest-path "$root/Cargo.toml" -p wakesteer-tests --example firmware_inputs -- "$work" 1
policy=${1:-$work/policy.bin}
fw="$root/firmware-example"
(cd "$fw" && WAKESTEER_POLICY="$policy" WAKESTEER_TRACE="$work/trace.bin" cargo build -q --release --bins)
elf_dir="$fw/target/thumbv7em-none-eabihf/release"
bash "$root/scripts/build-c-firmware.sh" "$policy" "$work/trace.bin" "$work/c"

# Instructions executed between the two markers of ELF; QEMU's output goes to OUT.
count_step() {
  local elf=$1 out=$2 begin end
  addr() {
    local v
    v=$(arm-none-eabi-nm "$elf" | awk -v s="$1" '$3 == s {print $1}')
    printf "%08x" $(( 0x$v & ~1 ))  # Thumb symbols carry bit 0; the trace shows the even PC
  }
  begin=$(addr wakesteer_mark_begin); end=$(addr wakesteer_mark_end)
  rm -f "$work/exec.fifo" "$work/count.txt"
  mkfifo "$work/exec.fifo"
  # awk reads the whole trace (never exits early, so QEMU never writes into a closed pipe)
  # and counts the instructions from the begin marker up to the end marker.
  awk -v b="$begin" -v e="$end" 'done {next} index($0, "/" b "/") {on=1} on && index($0, "/" e "/") {print n > "'"$work/count.txt"'"; done=1; next} on {n++}' \
    < "$work/exec.fifo" &
  local awk_pid=$!
  timeout 600 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial null \
    -semihosting-config enable=on,target=native -singlestep -d exec,nochain -D "$work/exec.fifo" \
    -kernel "$elf" > "$out"
  wait $awk_pid
  cat "$work/count.txt"
}
sections() {
  arm-none-eabi-size -A "$1" | awk '$1 ~ /^\.(vector_table|text|rodata|ARM\.exidx|data|bss|uninit)$/ {printf "  %-14s %8d\n", $1, $2}'
}

insns=$(count_step "$elf_dir/count" "$work/rust.txt")
stack=$(awk '/^STACK/ {print $2}' "$work/rust.txt")
sizes=$(awk '/^SIZES/' "$work/rust.txt")
macs=$(echo "$sizes" | awk '{print $7}')
c_insns=$(count_step "$work/c/count-c.elf" "$work/c.txt")
c_stack=$(awk '/^STACK / {print $2}' "$work/c.txt")
c_init_stack=$(awk '/^STACK_INIT/ {print $2}' "$work/c.txt")
c_validate_stack=$(awk '/^STACK_VALIDATE/ {print $2}' "$work/c.txt")
c_size=$(awk '/^SIZES/ {print $3 " (storage " $5 ")"}' "$work/c.txt")
echo "## Cortex-M4F (QEMU mps2-an386) measurements"
echo "instructions per Controller::step:  $insns"
echo "actor multiply-accumulates:         $macs"
awk -v i="$insns" -v m="$macs" 'BEGIN { printf "instructions per MAC:               %.3f\n", i / m }'
echo "stack used by one step:             $stack bytes"
echo "size_of Policy / Controller:        $(echo "$sizes" | awk '{print $3 " / " $5}') bytes"
echo "firmware ELF sections (arm-none-eabi-size -A):"
sections "$elf_dir/firmware"
echo "## C firmware over the C ABI (firmware-example/c/, same blob and trace)"
echo "instructions per wakesteer_controller_step: $c_insns ($(( c_insns - insns )) more than Controller::step)"
echo "stack used by one step:             $c_stack bytes"
echo "stack used by wakesteer_blob_validate: $c_validate_stack bytes"
echo "stack used by wakesteer_controller_init: $c_init_stack bytes"
echo "controller state (wakesteer_controller_size): $c_size bytes"
echo "C firmware ELF sections (arm-none-eabi-size -A):"
sections "$work/c/firmware-c.elf"
