#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# One entry point for a fresh Debian 12 machine:
#   ./dev.sh demo   install what is needed, build, compress and decompress the example
#   ./dev.sh test   install what is needed, build, run every test
#   ./dev.sh build  install and build only
#   ./dev.sh sanitize  install, build with ASan and UBSan, run every test under them
#   ./dev.sh fuzz   install, build the fuzz targets, run each briefly and the reproducers
# Set BUILD_DIR to build elsewhere (default: ./build).
set -euo pipefail
cd "$(dirname "$0")"
BUILD_DIR=${BUILD_DIR:-build}

# Debian's ParaView 5.11 (with its bundled VTK 9.2), CGAL, Eigen, GoogleTest, zstd;
# clang with libFuzzer for the fuzz targets (Testing/Fuzz).
# libhdf5-dev and libnetcdf-dev: ParaView's VTK::IOExodus links to them through CMake targets.
# Do not add libvtk9-dev: it conflicts with python3-paraview (two VTKs in one process).
PACKAGES=(paraview paraview-dev python3-paraview python3-numpy libcgal-dev libeigen3-dev
  mpi-default-dev libutfcpp-dev libdouble-conversion-dev liblz4-dev libzstd-dev zlib1g-dev libhdf5-dev libnetcdf-dev
  xvfb xauth cmake ninja-build g++ libgtest-dev python3-dev python3-matplotlib python3-pybind11 python3-pytest
  clang libclang-rt-14-dev libzfp-dev libmeshoptimizer-dev libdraco-dev)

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
  sanitize_tests
  fuzz_tests
}

# The libFuzzer targets of the decoders (Testing/Fuzz, its own clang build with
# ASan and UBSan): a short run of each from the checked-in seeds, and every
# reproducer of an earlier finding. Any finding fails the run.
fuzz_tests() {
  local dir=${FUZZ_BUILD_DIR:-$BUILD_DIR-fuzz}
  cmake -S Testing/Fuzz -B "$dir" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
  cmake --build "$dir" -j "$(nproc)"
  # One fuzzer at a time: each takes a core, and a run squeezed for time
  # could report a slow input (over -timeout=1 s) that is only slow here.
  ctest --test-dir "$dir" --output-on-failure -j 1
}

# The whole suite again, built with AddressSanitizer and UndefinedBehaviorSanitizer
# (pvpython, pvbatch and paraview load our libraries with the runtimes
# preloaded): any report fails the run, whether or not its test noticed.
sanitize_tests() {
  local dir=${SANITIZE_BUILD_DIR:-$BUILD_DIR-sanitize}
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTWC_SANITIZE=ON
  cmake --build "$dir" -j "$(nproc)"
  local logs="$dir/sanitizer-logs"
  rm -rf "$logs"
  mkdir -p "$logs"
  logs=$(cd "$logs" && pwd)
  local status=0
  # Open MPI on this one machine through its own shared-memory and TCP
  # transports: the UCX and libfabric ones it would otherwise load (VTK's
  # DIY and IOSS start MPI even in a serial run) allocate in their plugins'
  # constructors and are unloaded before exit, so that LeakSanitizer
  # reports, now and then, a leak in "<unknown module>" that no suppression
  # can name.
  OMPI_MCA_pml=ob1 OMPI_MCA_btl=self,vader,tcp OMPI_MCA_osc='^ucx' \
  ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:log_path=$logs/asan" \
  LSAN_OPTIONS="suppressions=$PWD/Testing/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$logs/ubsan" \
    ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" || status=$?
  if compgen -G "$logs/*" > /dev/null; then
    echo "dev.sh: the sanitizers reported:" >&2
    for f in "$logs"/*; do
      echo "== $f" >&2
      head -n 60 "$f" >&2
    done
    return 1
  fi
  echo "dev.sh: sanitizer suite: 0 sanitizer reports"
  return "$status"
}

case "${1:-}" in
  demo) demo ;;
  test) run_tests ;;
  build) build ;;
  sanitize) install_packages; sanitize_tests ;;
  fuzz) install_packages; fuzz_tests ;;
  *) echo "usage: ./dev.sh demo | test | build | sanitize | fuzz" >&2; exit 2 ;;
esac
