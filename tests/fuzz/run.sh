#!/usr/bin/env bash
# Runs every fuzz target of build/fuzz for a fixed time each, starting from its seed corpus
# (copied, so the repository's corpus only changes by hand). A crash, a sanitizer report, a
# wrong success or an input slower than one second fails the run and leaves the input in
# build/fuzz/findings/<target>/.
#
#   tests/fuzz/run.sh [seconds per target, default 30]
#   tests/fuzz/run.sh --replay    every seed once, under the sanitizers (what CI runs)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-30}
if [ "$seconds" = "--replay" ]; then
  status=0
  for binary in build/fuzz/tests/fuzz/fuzz_*; do
    [ -x "$binary" ] || continue
    name=$(basename "$binary")
    if "$binary" -runs=0 "tests/fuzz/corpus/${name#fuzz_}" >"build/fuzz/$name.replay.txt" 2>&1; then
      echo "$name: $(ls "tests/fuzz/corpus/${name#fuzz_}" | wc -l) seeds replayed, no finding"
    else
      echo "$name: FINDING on a seed, see build/fuzz/$name.replay.txt"
      status=1
    fi
  done
  exit $status
fi
build=build/fuzz/tests/fuzz
status=0
for binary in "$build"/fuzz_*; do
  [ -x "$binary" ] || continue
  name=$(basename "$binary")
  corpus=build/fuzz/corpus/${name#fuzz_}
  findings=build/fuzz/findings/$name
  mkdir -p "$corpus" "$findings"
  cp -n "tests/fuzz/corpus/${name#fuzz_}"/* "$corpus"/ 2>/dev/null || true
  if "$binary" "$corpus" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 \
      -artifact_prefix="$findings/" -print_final_stats=1 >"$findings/log.txt" 2>&1; then
    echo "$name: $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$findings/log.txt" \
      | grep -o '[0-9]*$') runs, no finding"
  else
    echo "$name: FINDING, see $findings/log.txt"
    grep -m3 -E 'wrong success|ERROR|runtime error' "$findings/log.txt" || true
    status=1
  fi
done
exit $status
