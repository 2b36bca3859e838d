#!/usr/bin/env bash
# Regenerates the C ABI's header runtime-ffi/include/wakesteer.h with cbindgen
# (runtime-ffi/cbindgen.toml). With --check it writes nothing and fails, showing the diff,
# if the committed header is not what cbindgen generates from the current sources (CI:
# scripts/test.sh runs it).
#   usage: scripts/gen-header.sh [--check]
set -euo pipefail
cd "$(dirname "$0")/../runtime-ffi"
header=include/wakesteer.h
command -v cbindgen >/dev/null 2>&1 || { echo "gen-header: cbindgen not found (run scripts/setup.sh)" >&2; exit 2; }
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
cbindgen --quiet --config cbindgen.toml --crate wakesteer-ffi --output "$tmp" .
if [ "${1:-}" = "--check" ]; then
  if ! diff -u "$header" "$tmp"; then
    echo "gen-header: runtime-ffi/$header is out of date: run scripts/gen-header.sh and commit it" >&2
    exit 1
  fi
  echo "gen-header: runtime-ffi/$header is current"
else
  cp "$tmp" "$header"
  echo "gen-header: wrote runtime-ffi/$header"
fi
