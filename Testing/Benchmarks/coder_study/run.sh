#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The grouped multi-symbol band coder study (docs/BENCHMARKS.md, "A faster band
# coder: what the bytes say"): a copy of TWC that dumps the symbols its mesh
# band coder codes, encodes of cow, dance, horse-gallop and vlasic-crane at 1,
# 2 and 4 bpvf, and an estimator of candidate coders' bytes against the
# current coder's. A measurement: nothing here is built by CMake or shipped.
#
#   Testing/Benchmarks/coder_study/run.sh PEERS_DIR [WORK]
#
# PEERS_DIR holds cow.pvd, dance.pvd, horse-gallop.pvd, vlasic-crane.pvd
# (Testing/tools/npz_to_series.py of ../shared/data); WORK defaults to
# /tmp/coder-study. About 15 min on 2 cores, most of it the build.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../../.." && pwd)
peers=$1
work=${2:-/tmp/coder-study}
export OUT=$work/out DUMP=$work/dump
mkdir -p "$OUT" "$DUMP"
# 1. This commit with the dump (TWC_DUMP_BANDS=prefix: one file per band,
#    rewritten by every encodeBand call, so that the last call, the file's
#    bytes, remains).
# The study ran at d3f99ab, the last commit before the grouped coder, whose
# default band coder is the binary one the dump instruments.
rm -rf "$work/src"
git clone -q "$repo" "$work/src"
git -C "$work/src" checkout -q d3f99ab
git -C "$work/src" apply "$here/dump.patch"
cmake -S "$work/src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release > "$work/cmake.log"
nice -n 10 ninja -C "$work/build" twc > "$work/build.log"
# 2. The encodes, one at a time.
for s in cow dance horse-gallop vlasic-crane; do
  for r in 1 2 4; do
    d=$DUMP/${s}_$r; rm -rf "$d"; mkdir -p "$d"
    TWC_DUMP_BANDS=$d/b "$work/build/bin/twc" encode "$peers/$s.pvd" -o "$OUT/${s}_$r.twc" --rate $r \
      --threads 1 > "$OUT/${s}_$r.log" 2>&1
    "$work/build/bin/twc" info "$OUT/${s}_$r.twc" > "$OUT/${s}_$r.info"
  done
done
# 3. Every variant, then the best one at three adaptation limits.
g++ -O2 -std=c++17 -o "$work/estimate" "$here/estimate.cxx"
for s in cow dance horse-gallop vlasic-crane; do
  for r in 1 2 4; do
    "$work/estimate" "$DUMP/${s}_$r"/*.bin > "$OUT/est_${s}_$r.csv"
    for L in 1024 2048 4096; do
      TWC_EST_FAST_LIMIT=$L TWC_EST_ONLY=G16_c4x4_mkp4_sctx9 "$work/estimate" "$DUMP/${s}_$r"/*.bin \
        > "$OUT/best_${L}_${s}_$r.csv"
    done
  done
done
/usr/bin/python3 "$here/summary.py" check
/usr/bin/python3 "$here/best_table.py"
