#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# One entry point for a fresh Debian 12 machine:
#   ./dev.sh demo   install what is needed, build, compress and decompress the example
#   ./dev.sh test   install what is needed, build, run every test
#   ./dev.sh build  install and build only
# Set BUILD_DIR to build elsewhere (default: ./build).
set -euo pipefail
cd "$(dirname "$0")"
BUILD_DIR=${BUILD_DIR:-build}

# Debian's ParaView 5.11 (with its bundled VTK 9.2), CGAL, Eigen, GoogleTest, zstd.
# libhdf5-dev and libnetcdf-dev: ParaView's VTK::IOExodus links to them through CMake targets.
# Do not add libvtk9-dev: it conflicts with python3-paraview (two VTKs in one process).
PACKAGES=(paraview paraview-dev python3-paraview python3-numpy libcgal-dev libeigen3-dev
  mpi-default-dev libutfcpp-dev libdouble-conversion-dev liblz4-dev libzstd-dev zlib1g-dev libhdf5-dev libnetcdf-dev
  xvfb xauth cmake ninja-build g++ libgtest-dev python3-dev python3-matplotlib)

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "dev.sh: all packages are installed"
    return
  fi
  echo "dev.sh: installing ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  "${sudo[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
}

build() {
  install_packages
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$BUILD_DIR" -j "$(nproc)"
}

demo() {
  build
  local twc="$BUILD_DIR/bin/twc" ex="$BUILD_DIR/Data" out="$BUILD_DIR/demo"
  mkdir -p "$out"
  echo
  echo "== compress the example (Data/: a deforming closed surface) at 2 bits per vertex per frame"
  "$twc" encode "$ex/wave.pvd" -o "$out/wave.twc" --rate 2
  echo
  echo "== decompress it into a PVD series"
  "$twc" decode "$out/wave.twc" -o "$out/wave-decoded.pvd"
  echo
  echo "== rate and error of the decoded sequence against the original"
  "$twc" compare "$ex/wave.pvd" "$out/wave.twc"
  echo
  echo "Open $out/wave-decoded.pvd in ParaView to look at it; 'twc info $out/wave.twc' shows the file."
}

run_tests() {
  build
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
}

case "${1:-}" in
  demo) demo ;;
  test) run_tests ;;
  build) build ;;
  *) echo "usage: ./dev.sh demo | test | build" >&2; exit 2 ;;
esac
