#!/usr/bin/env bash
# Sets up a Debian 12 machine for valveflow and builds it.
#   scripts/setup.sh            install missing packages, configure and build the valveflow executable
#                               into ./build (what the README's first command runs)
#   scripts/setup.sh --tests    the same, then build everything: tests and benchmarks too (the README's
#                               test command)
#   scripts/setup.sh --no-build install missing packages only
# Idempotent: when every package is present it only runs the (incremental) build.
# Environment: BUILD_DIR (default build), BUILD_TYPE (default Release), CMAKE_ARGS (extra configure flags).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build git ca-certificates pkg-config python3
  libeigen3-dev libhdf5-openmpi-dev libopenmpi-dev openmpi-bin libhypre-dev
  libgtest-dev libbenchmark-dev libtomlplusplus-dev libfmt-dev libcli11-dev libmuparser-dev
  python3-matplotlib)
# matplotlib draws the plots a run writes at its end (valve.png of the valve scenes) and the
# work-precision plot of `valveflow study`. The optional ParaView reader test and the scripts that read
# viz/ files use these when present (VALVEFLOW_VIZ=1 installs them); nothing else needs them.
if [ "${VALVEFLOW_VIZ:-0}" = 1 ]; then
  packages+=(paraview python3-paraview xvfb xauth hdf5-tools python3-h5py)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

case "${1:-}" in
  ""|--tests) ;;
  --no-build) exit 0 ;;
  *) echo "setup: unknown option '$1' (use --tests or --no-build)" >&2; exit 2 ;;
esac

BUILD_DIR=${BUILD_DIR:-build}
BUILD_TYPE=${BUILD_TYPE:-Release}
extra=()
[ "${CI:-}" = true ] && extra+=(-DVALVEFLOW_WERROR=ON)
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" "${extra[@]}" ${CMAKE_ARGS:-}
fi
if [ "${1:-}" = "--tests" ]; then
  cmake --build "$BUILD_DIR" -j2
else
  cmake --build "$BUILD_DIR" -j2 --target valveflow
fi
