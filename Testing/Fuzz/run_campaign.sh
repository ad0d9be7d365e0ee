#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# A fuzzing campaign: every target in turn (one fuzzer process at a time),
# each for RUNS executions or MAX_SECONDS, whichever comes first, from
# CORPUS/<target> (copied to OUT/<target>/corpus, which keeps growing over
# campaigns; the tree's corpus is never written). Writes OUT/<target>/log
# and OUT/summary.tsv (executions, exec/s, the decoders each input reached,
# the targets' outcome counts, findings). Usage, from the repository:
#
#   Testing/Fuzz/run_campaign.sh [target ...]
#
# Environment: BUILD (default build-fuzz), CORPUS (default Testing/Fuzz/corpus,
# see make_corpus.py), OUT (default $BUILD/campaign), RUNS (default 10000000),
# MAX_SECONDS (default 3600, per target), MAX_LEN (if set: -max_len, and only
# the seeds up to that size; large valid inputs, such as a real mesh's
# connectivity, take 100 ms an execution under the sanitizers), SLOW_MS
# (default 50: seeds that take longer once are left out of a new campaign
# corpus, so that the executions go to inputs that mutate fast).
set -u
here=$(cd "$(dirname "$0")" && pwd)
BUILD=${BUILD:-build-fuzz}
CORPUS=${CORPUS:-$here/corpus}
OUT=${OUT:-$BUILD/campaign}
RUNS=${RUNS:-10000000}
MAX_SECONDS=${MAX_SECONDS:-3600}
MAX_LEN=${MAX_LEN:-}
SLOW_MS=${SLOW_MS:-50}
targets=${*:-"fuzz_header fuzz_array fuzz_cells fuzz_valence fuzz_connectivity fuzz_decode fuzz_inspect fuzz_decode_crcfix fuzz_band fuzz_roundtrip"}
mkdir -p "$OUT"
[ -f "$OUT/summary.tsv" ] || printf 'target\texecutions\texec/s\tseconds\tresult\tfindings\treached\toutcomes\n' > "$OUT/summary.tsv"
for t in $targets; do
  dir="$OUT/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  fresh=$(ls "$dir/corpus" | wc -l)
  if [ -d "$CORPUS/$t" ]; then
    if [ -n "$MAX_LEN" ]; then
      find "$CORPUS/$t" -type f -size -"$((MAX_LEN + 1))"c -exec cp -n {} "$dir/corpus/" \;
    else
      cp -n "$CORPUS/$t"/* "$dir/corpus/" 2>/dev/null
    fi
  fi
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
  if [ "$fresh" -eq 0 ] && [ -n "$(ls "$dir/corpus")" ]; then
    "$BUILD/$t" "$dir/corpus"/* 2>&1 | sed -n 's/^Executed \(.*\) in \([0-9]*\) ms$/\2 \1/p' |
      while read -r ms file; do [ "$ms" -gt "$SLOW_MS" ] && rm -f "$file"; done
  fi
  start=$(date +%s)
  TWC_FUZZ_STATS=1 "$BUILD/$t" -runs="$RUNS" -max_total_time="$MAX_SECONDS" \
    -rss_limit_mb=2560 -malloc_limit_mb=2048 -timeout=1 -print_final_stats=1 ${MAX_LEN:+-max_len=$MAX_LEN} \
    -artifact_prefix="$dir/artifacts/" "$dir/corpus" > "$dir/log" 2>&1
  result=$?
  seconds=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log")
  findings=$(ls "$dir/artifacts" | tr '\n' ' ')
  reached=$(sed -n 's/^twc-fuzz-stats: reached \([^ ]*\) \([0-9]*\) inputs.*/\1=\2/p' "$dir/log" | grep -v '=0$' | tr '\n' ' ')
  events=$(sed -n 's/^twc-fuzz-stats: event \(.*\) \([0-9]*\)$/\1=\2/p' "$dir/log" | tr ' ' '_' | tr '\n' ' ')
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "${execs:-?}" "${rate:-?}" "$seconds" "$result" "${findings:-none}" "$reached" "$events" >> "$OUT/summary.tsv"
  echo "$t: $execs executions in $seconds s, exit $result, findings: ${findings:-none}"
done
