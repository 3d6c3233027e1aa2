#!/usr/bin/env bash
# Runs the fuzz targets of build/fuzz from their seed corpora (copied, so the repository's corpus
# only changes by hand). A crash, a sanitizer report, a wrong success or an input slower than one
# second fails the run and leaves the input in build/fuzz/findings/<target>/.
#
#   tests/fuzz/run.sh [seconds per target, default 30]   exploratory: new inputs every run
#   tests/fuzz/run.sh --ci        a fixed number of inputs per target from a fixed random seed,
#                                 8-25 s each here: the same inputs on every run (for CI)
#   tests/fuzz/run.sh --replay    every seed once, under the sanitizers (what CI runs)
#
# The targets run one per core, side by side (CTRL_FUZZ_JOBS=N for N at a time).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=build/fuzz/tests/fuzz
mode=${1:-30}
if [ "$mode" = "--replay" ]; then
  status=0
  for binary in "$build"/fuzz_*; do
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

# Inputs per target in --ci mode: 8-25 s of each target on this project's 2-core CI machine, about
# 70 s for all nine two at a time (the solvers' targets run 300 to 13,000 inputs a second under
# the sanitizers, PID 80,000).
declare -A ci_runs=([fuzz_are]=40000 [fuzz_delta_u_mpc]=30000 [fuzz_dp]=60000 [fuzz_ilqr]=6000
  [fuzz_model]=200000 [fuzz_mpc]=30000 [fuzz_pid]=1000000 [fuzz_qp]=40000
  [fuzz_time_varying_mpc]=30000)
# One target's run; its line of the summary goes to $findings/summary.txt and its verdict to
# $findings/status (0 clean, 1 finding), so that targets can run side by side.
run_target() {
  local binary=$1 name corpus findings budget runs count seconds
  name=$(basename "$binary")
  findings=build/fuzz/findings/$name
  mkdir -p "$findings"
  if [ "$mode" = "--ci" ]; then
    corpus=$(mktemp -d)  # a fresh copy: the same start on every run
    budget=(-seed=1 "-runs=${ci_runs[$name]:-10000}")
  else
    corpus=build/fuzz/corpus/${name#fuzz_}  # grows from run to run
    mkdir -p "$corpus"
    budget=("-max_total_time=$mode")
  fi
  cp -n "tests/fuzz/corpus/${name#fuzz_}"/* "$corpus"/ 2>/dev/null || true
  if "$binary" "$corpus" "${budget[@]}" -timeout=1 -rss_limit_mb=2048 \
      -artifact_prefix="$findings/" -print_final_stats=1 >"$findings/log.txt" 2>&1; then
    runs=$(grep -m1 -o 'Done [0-9]* runs in [0-9]*' "$findings/log.txt" || echo 'Done ? runs in ?')
    read -r _ count _ _ seconds <<<"$runs"
    echo "$name: $count runs in $seconds s, no finding" >"$findings/summary.txt"
    echo 0 >"$findings/status"
  else
    { echo "$name: FINDING, see $findings/log.txt"
      grep -m3 -E 'wrong success|ERROR|runtime error' "$findings/log.txt" || true
    } >"$findings/summary.txt"
    echo 1 >"$findings/status"
  fi
  if [ "$mode" = "--ci" ]; then rm -rf "$corpus"; fi
}

# Each libFuzzer process runs on one core: as many targets at a time as there are cores
# ($CTRL_FUZZ_JOBS to override). A target's inputs do not depend on what runs beside it.
jobs_max=${CTRL_FUZZ_JOBS:-$(nproc)}
names=()
for binary in "$build"/fuzz_*; do
  [ -x "$binary" ] || continue
  names+=("$(basename "$binary")")
  rm -f "build/fuzz/findings/${names[-1]}/status" "build/fuzz/findings/${names[-1]}/summary.txt"
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n || true; done
  run_target "$binary" &
done
wait
status=0
for name in "${names[@]}"; do
  cat "build/fuzz/findings/$name/summary.txt" 2>/dev/null || echo "$name: the run did not finish"
  [ "$(cat "build/fuzz/findings/$name/status" 2>/dev/null)" = 0 ] || status=1
done
exit $status
