#!/usr/bin/env bash
# Start (or resume) a long `trainer reproduce` study in the background, from a binary of its
# own, so that edits and rebuilds of the working tree cannot change it half-way.
#
#   scripts/study.sh OUT [reproduce flags...]
#   scripts/study.sh /work/studies/paper --config configs/paper-lagrangian.toml --jobs 2
#
# The first call copies target/release/trainer to OUT/bin/trainer (with the commit it was
# built from in OUT/bin/COMMIT) and writes the flags to OUT/bin/ARGS; every later call reuses
# that binary and those flags, so re-running the same command after a kill or a reboot
# resumes the study (finished runs are skipped, killed ones resume from their checkpoint).
# The log is appended to OUT/study.log; the process id is in OUT/bin/PID.
# Relative paths in the config (surrogate, box cache) are read from the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: scripts/study.sh OUT [reproduce flags...]" >&2; exit 2; }
out=$1
shift
mkdir -p "$out/bin"
if [ -f "$out/bin/PID" ] && kill -0 "$(cat "$out/bin/PID")" 2>/dev/null; then
    echo "study in $out is already running (pid $(cat "$out/bin/PID")); log: $out/study.log"
    exit 0
fi
if [ ! -x "$out/bin/trainer" ]; then
    [ -x target/release/trainer ] || { echo "build first: cargo build --release --bin trainer" >&2; exit 1; }
    if ! git diff --quiet HEAD -- trainer env sim export runtime-nostd plot Cargo.lock; then
        echo "the working tree has uncommitted source changes: commit them so the study's binary has a commit" >&2
        exit 1
    fi
    cp target/release/trainer "$out/bin/trainer"
    git rev-parse HEAD > "$out/bin/COMMIT"
    printf '%s\n' "$@" > "$out/bin/ARGS"
    echo "study binary: $out/bin/trainer (commit $(cat "$out/bin/COMMIT"))"
elif [ $# -gt 0 ] && ! diff -q <(printf '%s\n' "$@") "$out/bin/ARGS" >/dev/null; then
    echo "flags differ from the study's first call ($out/bin/ARGS); resume with no flags or the same ones" >&2
    exit 1
fi
mapfile -t args < "$out/bin/ARGS"
# shellcheck source=/dev/null
source scripts/libtorch-env.sh
nohup "$out/bin/trainer" reproduce --out "$out" "${args[@]}" >> "$out/study.log" 2>&1 &
echo $! > "$out/bin/PID"
echo "study started in $out (pid $!); log: $out/study.log"
