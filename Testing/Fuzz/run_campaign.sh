#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# A fuzzing campaign: every target in turn (one fuzzer process at a time),
# each for RUNS executions or MAX_SECONDS, whichever comes first, from
# CORPUS/<target> (copied to OUT/<target>/corpus, which keeps growing over
# campaigns; the tree's corpus is never written). Writes OUT/<target>/log
# and OUT/summary.tsv (executions, exec/s, the decoders each input reached,
# findings). Usage, from the repository:
#
#   Testing/Fuzz/run_campaign.sh [target ...]
#
# Environment: BUILD (default build-fuzz), CORPUS (default Testing/Fuzz/corpus,
# see make_corpus.py), OUT (default $BUILD/campaign), RUNS (default 10000000),
# MAX_SECONDS (default 3600, per target).
set -u
here=$(cd "$(dirname "$0")" && pwd)
BUILD=${BUILD:-build-fuzz}
CORPUS=${CORPUS:-$here/corpus}
OUT=${OUT:-$BUILD/campaign}
RUNS=${RUNS:-10000000}
MAX_SECONDS=${MAX_SECONDS:-3600}
targets=${*:-"fuzz_header fuzz_array fuzz_cells fuzz_valence fuzz_connectivity fuzz_decode fuzz_inspect fuzz_decode_crcfix fuzz_band fuzz_roundtrip"}
mkdir -p "$OUT"
[ -f "$OUT/summary.tsv" ] || printf 'target\texecutions\texec/s\tseconds\tresult\tfindings\treached\n' > "$OUT/summary.tsv"
for t in $targets; do
  dir="$OUT/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  [ -d "$CORPUS/$t" ] && cp -n "$CORPUS/$t"/* "$dir/corpus/" 2>/dev/null
  start=$(date +%s)
  TWC_FUZZ_STATS=1 "$BUILD/$t" -runs="$RUNS" -max_total_time="$MAX_SECONDS" \
    -rss_limit_mb=2560 -malloc_limit_mb=2048 -timeout=1 -print_final_stats=1 \
    -artifact_prefix="$dir/artifacts/" "$dir/corpus" > "$dir/log" 2>&1
  result=$?
  seconds=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log")
  findings=$(ls "$dir/artifacts" | tr '\n' ' ')
  reached=$(sed -n 's/^twc-fuzz-stats: reached \([^ ]*\) \([0-9]*\) inputs.*/\1=\2/p' "$dir/log" | grep -v '=0$' | tr '\n' ' ')
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "${execs:-?}" "${rate:-?}" "$seconds" "$result" "${findings:-none}" "$reached" >> "$OUT/summary.tsv"
  echo "$t: $execs executions in $seconds s, exit $result, findings: ${findings:-none}"
done
