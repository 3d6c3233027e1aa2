#!/usr/bin/env bash
# Compile cost of ctrl: the user CPU seconds and peak memory of `$CXX -c` on the one-function
# programs of bench/compile_cost/, as ratios to a plain Eigen program (baseline.cpp) compiled with
# the same flags in the same run, and the heaviest translation units of a build made with
# -DCTRL_COMPILE_REPORT=ON. Uses /usr/bin/time (Debian package "time").
#
#   bench/compile_cost.sh [--runs N] [--limit R] [--memory-limit MB] [--report FILE]
#
# --runs N           compiles of each program, the median is reported (default 3); a program
#                    over its limit after fewer than 3 runs is measured again, 3 times
#                    alternating with the baseline, and judged on those medians, so that one
#                    slow or fast moment of a shared machine cannot fail the check alone
# --limit R          fail when a program takes more than R times the baseline, or when each
#                    further DARE size of dare_four_sizes takes more than R/4 times (default 6)
# --memory-limit MB  fail when a translation unit of the report needs more (default 600); the
#                    programs' peak memory is printed beside their times
# --report FILE      also check the per-file log of a -DCTRL_COMPILE_REPORT=ON build
#                    (build/default/compile_report.txt after the test workflow)
#
# CXX (default g++) and CXXFLAGS (default -O2) select the compiler and flags.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
runs=3
limit=6
memory_limit=600
report=""
while [ $# -gt 0 ]; do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --limit) limit=$2; shift 2 ;;
    --memory-limit) memory_limit=$2; shift 2 ;;
    --report) report=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
cxx=${CXX:-g++}
read -r -a flags <<<"${CXXFLAGS:--O2}"
eigen=$(pkg-config --cflags-only-I eigen3 2>/dev/null | sed 's/^-I//; s/ *$//')
eigen=${eigen:-/usr/include/eigen3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Median user seconds and peak MB of $runs compiles of one file: "seconds megabytes".
measure() {
  local file=$1
  for ((r = 0; r < runs; r++)); do
    /usr/bin/time -f "%U %M" -o "$work/t" "$cxx" -std=c++17 "${flags[@]}" -I "$root/include" \
      -isystem "$eigen" -c "$file" -o "$work/out.o"
    cat "$work/t"
  done | sort -n | awk -v n="$runs" '{u[NR] = $1; if ($2 > m) m = $2}
    END {printf "%.2f %.0f\n", u[int((n + 1) / 2)], m / 1024}'
}

# Median user seconds of 3 compiles of the baseline alternating with 3 of each named program,
# "name seconds" per line: ratios from compiles made moments apart.
remeasure() {
  local name r s
  for ((r = 0; r < 3; r++)); do
    for name in baseline "$@"; do
      read -r s _ < <(runs=1 measure "$root/bench/compile_cost/$name.cpp")
      echo "$name $s"
    done
  done | sort -k1,1 -k2,2n | awk '{v[$1, ++n[$1]] = $2} END {for (k in n) print k, v[k, 2]}'
}

ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
over() { awk -v r="$1" -v l="$2" 'BEGIN {exit !(r > l)}'; }
# Each further DARE size of dare_four_sizes (three more than dare_fixed) in baselines.
further_size() { awk -v f="$1" -v o="$2" -v b="$3" 'BEGIN {printf "%.2f", (f - o) / 3 / b}'; }
further_limit=$(awk -v l="$limit" 'BEGIN {print l / 4}')

status=0
read -r base base_mb < <(measure "$root/bench/compile_cost/baseline.cpp")
echo "compile cost with $cxx ${flags[*]}, median of $runs (baseline.cpp: ${base} s, ${base_mb} MB)"
printf "%-22s %8s %8s %9s\n" "translation unit" "user s" "ratio" "peak MB"
declare -A seconds
failing=()
for file in "$root"/bench/compile_cost/*.cpp; do
  name=$(basename "$file" .cpp)
  [ "$name" = baseline ] && continue
  read -r s mb < <(measure "$file")
  seconds[$name]=$s
  r=$(ratio "$s" "$base")
  flag=""
  if [ "$name" != dare_four_sizes ] && over "$r" "$limit"; then
    flag="  > ${limit}x"
    failing+=("$name")
  fi
  printf "%-22s %8s %8s %9s%s\n" "$name" "$s" "${r}x" "$mb" "$flag"
done
further=""
if [ -n "${seconds[dare_four_sizes]:-}" ] && [ -n "${seconds[dare_fixed]:-}" ]; then
  further=$(further_size "${seconds[dare_four_sizes]}" "${seconds[dare_fixed]}" "$base")
  echo "each further DARE size: ${further}x the baseline"
  if over "$further" "$further_limit"; then
    echo "  more than ${further_limit}x"
    failing+=(dare_fixed dare_four_sizes)
  fi
fi
if [ ${#failing[@]} -gt 0 ] && [ "$runs" -lt 3 ]; then
  echo "over the limit after $runs run(s); measured again, 3 times alternating with the baseline:"
  declare -A again
  mapfile -t names < <(printf "%s\n" "${failing[@]}" | sort -u)
  while read -r name s; do again[$name]=$s; done < <(remeasure "${names[@]}")
  echo "  baseline.cpp: ${again[baseline]} s"
  failing=()
  for name in $(printf "%s\n" "${!again[@]}" | sort); do
    [ "$name" = baseline ] || [ "$name" = dare_four_sizes ] && continue
    r=$(ratio "${again[$name]}" "${again[baseline]}")
    flag=""
    if over "$r" "$limit"; then
      flag="  > ${limit}x"
      failing+=("$name")
    fi
    printf "  %-20s %8s %8s%s\n" "$name" "${again[$name]}" "${r}x" "$flag"
  done
  if [ -n "${again[dare_four_sizes]:-}" ]; then
    further=$(further_size "${again[dare_four_sizes]}" "${again[dare_fixed]}" "${again[baseline]}")
    echo "  each further DARE size: ${further}x the baseline"
    if over "$further" "$further_limit"; then
      echo "    more than ${further_limit}x"
      failing+=(further)
    fi
  fi
fi
[ ${#failing[@]} -eq 0 ] || status=1

if [ -n "$report" ]; then
  echo "heaviest translation units of $report (user s, peak MB):"
  sort -k3 -n -r "$report" | awk '!seen[$1]++' | head -10 |
    awk '{printf "  %-44s %7.1f %6.0f\n", $1, $2, $3 / 1024}'
  heavy=$(awk -v l="$memory_limit" '$3 / 1024 > l' "$report" | wc -l)
  if [ "$heavy" -gt 0 ]; then
    echo "$heavy translation units need more than $memory_limit MB"
    status=1
  fi
fi
exit $status
