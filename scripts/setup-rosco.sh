#!/usr/bin/env bash
# ROSCO for the farm-controller tests (docs/rosco.md), installed only where missing
# (idempotent; under a second when everything is there):
#   apt: gfortran, cmake, libzmq3-dev, pkg-config (ROSCO's CMake finds libzmq through it;
#        without it the library builds silently without its ZeroMQ client)
#   pip, into the Python test venv (scripts/test-python.sh's; WAKESTEER_VENV to change):
#        rosco 2.10.x (ROSCO's toolbox and the DISCON sources) and pyzmq
#   build: ROSCO's libdiscon.so with its ZeroMQ client, by cmake + make from the controller
#        sources inside the rosco wheel (the wheel's prebuilt library has no ZeroMQ), into
#        ~/.cache/wakesteer/rosco-<version>/ (WAKESTEER_ROSCO_CACHE to change), outside the
#        repository; a second run finds it and builds nothing.
set -euo pipefail
sudo_cmd=""
[ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
pkgs=""
command -v gfortran >/dev/null 2>&1 || pkgs="$pkgs gfortran"
command -v cmake >/dev/null 2>&1 || pkgs="$pkgs cmake"
command -v pkg-config >/dev/null 2>&1 || pkgs="$pkgs pkg-config"
pkg-config --exists libzmq 2>/dev/null || pkgs="$pkgs libzmq3-dev"
if [ -n "$pkgs" ]; then
  echo "setup-rosco: apt-get install$pkgs"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq $pkgs >/dev/null
fi

venv=${WAKESTEER_VENV:-$HOME/.cache/wakesteer/python-test-venv}
if [ ! -x "$venv/bin/python" ]; then
  echo "setup-rosco: python3 -m venv $venv"
  python3 -m venv "$venv"
fi
if ! "$venv/bin/python" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
  echo "setup-rosco: $venv has Python $("$venv/bin/python" -V 2>&1); rosco 2.10 needs 3.11 or newer" >&2
  exit 1
fi
rosco_spec="rosco>=2.10.6,<2.11"
if ! "$venv/bin/python" - "$rosco_spec" <<'EOF' 2>/dev/null
import sys
from importlib.metadata import version
import zmq  # noqa: F401
v = tuple(int(x) for x in version("rosco").split(".")[:3])
sys.exit(not ((2, 10, 6) <= v < (2, 11)))
EOF
then
  echo "setup-rosco: pip install '$rosco_spec' pyzmq into $venv (about a minute)"
  t0=$SECONDS
  "$venv/bin/pip" install -q "$rosco_spec" pyzmq
  echo "setup-rosco: rosco installed in $((SECONDS - t0)) s"
fi

version=$("$venv/bin/python" -c 'from importlib.metadata import version; print(version("rosco"))')
cache=${WAKESTEER_ROSCO_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/wakesteer/rosco-$version}
lib="$cache/libdiscon.so"
# A library without the ZeroMQ client (libzmq was missing when it was built) is rebuilt.
if [ ! -f "$lib" ] || ! nm -D "$lib" 2>/dev/null | grep -q ' T zmq_client$'; then
  src=$("$venv/bin/python" -c 'import pathlib, rosco; print(pathlib.Path(rosco.__file__).parent / "controller")')
  [ -f "$src/CMakeLists.txt" ] || { echo "setup-rosco: no ROSCO sources at $src" >&2; exit 1; }
  echo "setup-rosco: building ROSCO $version's libdiscon.so with ZeroMQ into $cache"
  t0=$SECONDS
  build="$cache/build"
  rm -rf "$build"
  mkdir -p "$build"
  (cd "$build" && cmake -S "$src" -B . >cmake.log 2>&1 && make -j"${CARGO_BUILD_JOBS:-2}" >make.log 2>&1) || {
    echo "setup-rosco: the ROSCO build failed; its logs: $build/cmake.log, $build/make.log" >&2
    tail -n 20 "$build/make.log" "$build/cmake.log" >&2 2>/dev/null || true
    exit 1
  }
  if ! nm -D "$build/libdiscon.so" | grep -q ' T zmq_client$'; then
    echo "setup-rosco: $build/libdiscon.so has no ZeroMQ client: CMake did not find libzmq (see $build/cmake.log)" >&2
    exit 1
  fi
  cp "$build/libdiscon.so" "$lib.tmp" && mv "$lib.tmp" "$lib"
  echo "setup-rosco: built $lib in $((SECONDS - t0)) s"
fi
