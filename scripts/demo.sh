#!/usr/bin/env bash
# The main job on a small default: train a short I-SAC policy (configs/quick.toml, about
# 5 minutes), evaluate it through the runtime against the greedy baseline on an unseen box,
# export policy.bin, and run the Cortex-M4F firmware on it under QEMU over a 2,400-sample
# SCADA trace with faults, showing the commands it produced.
# DEMO_SYNTHETIC=1 skips training and uses seeded random actors of the paper's size.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
source scripts/libtorch-env.sh
# OUT may be absolute or relative (to the repository root); from here on it is absolute.
out=${OUT:-out}
mkdir -p "$out"
out=$(cd "$out" && pwd)
trainer="cargo run -q --release -p wakesteer-trainer --"
if [ "${DEMO_SYNTHETIC:-0}" = 1 ]; then
  $trainer export --synthetic --seed 1 --out "$out/policy.bin"
else
  $trainer train --config configs/quick.toml --out runs/quick-demo
  $trainer eval --run runs/quick-demo --duration 3000
  $trainer export --run runs/quick-demo --out "$out/policy.bin"
fi
$trainer scada-trace --seed 7 --samples 2400 --out "$out/trace.bin"
echo "running firmware under qemu-system-arm (mps2-an386, Cortex-M4F)..."
set +e
bash scripts/run-firmware.sh "$out/policy.bin" "$out/trace.bin" "$out/firmware-commands.txt"
code=$?
set -e
echo "firmware exit code: $code (0 = ok); commands in $out/firmware-commands.txt"
python3 - "$out/firmware-commands.txt" <<'PY'
import struct, sys
names = {0: "ok", 1: "warming up", 2: "sensor fault", 3: "network fault"}
rows = [l.split() for l in open(sys.argv[1]) if l.startswith("C ")]
f = lambda h: struct.unpack("<f", struct.pack("<I", int(h, 16)))[0]
print("step turbine yaw_offset_deg status")
for r in rows[:6] + rows[-6:]:
    print(f"{r[1]:>4} {r[2]:>7} {f(r[3]):>14.4f} {names[int(r[4])]}")
counts = {}
for r in rows:
    counts[names[int(r[4])]] = counts.get(names[int(r[4])], 0) + 1
print("status counts:", counts)
PY
exit $code
