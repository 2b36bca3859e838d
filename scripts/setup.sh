#!/usr/bin/env bash
# Installs what wakesteer needs and is missing; idempotent (a second run takes about a second).
#   apt: qemu-system-arm (runs the Cortex-M4F firmware), binutils-arm-none-eabi (size, nm),
#        fonts-dejavu-core (text in the PNG plots), gcc-arm-none-eabi and
#        libnewlib-arm-none-eabi (the C firmware over the C ABI, firmware-example/c/)
#   rustup: the thumbv7em-none-eabihf target, the rustfmt and clippy components (`make lint`)
#   cargo install: cbindgen (pinned: it generates the committed runtime-ffi/include/wakesteer.h,
#        which the tests compare byte for byte)
#   libtorch (torch 2.13.0 wheel from PyPI, for tch): scripts/setup-libtorch.sh
#   ROSCO for the farm-controller tests (gfortran, cmake, libzmq3-dev, pkg-config from apt;
#        rosco 2.10 and pyzmq from PyPI into the Python test venv; ROSCO's libdiscon.so with
#        its ZeroMQ client built into ~/.cache/wakesteer/rosco-<version>/): scripts/setup-rosco.sh
set -euo pipefail
sudo_cmd=""
[ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
pkgs=""
command -v qemu-system-arm >/dev/null 2>&1 || pkgs="$pkgs qemu-system-arm"
command -v arm-none-eabi-size >/dev/null 2>&1 || pkgs="$pkgs binutils-arm-none-eabi"
[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || pkgs="$pkgs fonts-dejavu-core"
command -v arm-none-eabi-gcc >/dev/null 2>&1 || pkgs="$pkgs gcc-arm-none-eabi"
[ -f /usr/lib/arm-none-eabi/newlib/libc.a ] || pkgs="$pkgs libnewlib-arm-none-eabi"
if [ -n "$pkgs" ]; then
  echo "setup: apt-get install$pkgs"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq $pkgs >/dev/null
fi
if ! rustup target list --installed | grep -qx thumbv7em-none-eabihf; then
  echo "setup: rustup target add thumbv7em-none-eabihf"
  rustup target add thumbv7em-none-eabihf
fi
cbindgen_version=0.29.4
if [ "$(cbindgen --version 2>/dev/null)" != "cbindgen $cbindgen_version" ]; then
  echo "setup: cargo install cbindgen $cbindgen_version (about 2 minutes)"
  cargo install cbindgen --locked --version "$cbindgen_version"
fi
for component in rustfmt clippy; do
  if ! rustup component list --installed | grep -q "^$component"; then
    echo "setup: rustup component add $component"
    rustup component add "$component"
  fi
done
bash "$(dirname "$0")/setup-libtorch.sh" >/dev/null
bash "$(dirname "$0")/setup-rosco.sh"
