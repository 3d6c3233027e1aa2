#!/usr/bin/env bash
# Builds ctrl's Cortex-M4F firmware, runs it under QEMU's mps2-an386 and checks it
# (docs/embedded.md):
#   1. cross-compiles one ELF per controller (pid, lqr, mpc, ilqr) with embedded/arm-none-eabi.cmake;
#   2. checks that a program with a deliberate `new` fails to link (the heap is a link error);
#   3. builds the host reference (the same scenarios in double, with g++) and runs each ELF under
#      QEMU with semihosting and -icount shift=0, with a timeout;
#   4. compares every firmware value with the host's within its derived float tolerance, and
#      reports sizes, stack and instructions per step, checking the budgets (the MPC step within
#      16 KiB of flash and 4 KiB of stack, the PID update within 1 KiB of flash).
# Exits non-zero on any failure. Output lands in build/embedded (results/report.md).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
start=$(date +%s)

packages=(cmake make g++ libeigen3-dev python3 binutils gcc-arm-none-eabi libnewlib-arm-none-eabi
  libstdc++-arm-none-eabi-newlib qemu-system-arm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}"
fi

build=build/embedded
results=$build/results
mkdir -p "$results"

echo "== host reference (double, g++), in the background"
g++ -std=c++17 -O2 -Wall -Wextra -Wpedantic -Wshadow -Werror -Iinclude -Iembedded \
  -isystem /usr/include/eigen3 embedded/host/reference.cpp -o "$build/host_reference" &
host_build=$!

echo "== firmware (arm-none-eabi-g++, Cortex-M4F, float)"
cmake -S embedded -B "$build" -DCMAKE_TOOLCHAIN_FILE="$root/embedded/arm-none-eabi.cmake" >/dev/null
cmake --build "$build" -j2

echo "== a deliberate new must not link"
if cmake --build "$build" --target heap_probe >"$results/heap_probe.log" 2>&1; then
  echo "FAIL: heap_probe linked: the heap is reachable"
  exit 1
fi
if ! grep -q "undefined reference to \`__wrap_malloc'" "$results/heap_probe.log"; then
  echo "FAIL: heap_probe failed to build for another reason:"
  cat "$results/heap_probe.log"
  exit 1
fi
echo "heap_probe: undefined reference to __wrap_malloc, as intended"

wait "$host_build"

failures=0
for program in pid lqr mpc ilqr; do
  echo "== $program under qemu-system-arm -M mps2-an386"
  "$build/host_reference" "$program" >"$results/$program.ref"
  rm -f "$results/$program.txt"
  status=0
  timeout 60 qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none \
    -chardev file,id=semihosting,path="$results/$program.txt" \
    -semihosting-config enable=on,target=native,chardev=semihosting \
    -icount shift=0 -kernel "$build/$program.elf" || status=$?
  if [ "$status" -ne 0 ]; then
    echo "FAIL: $program exited with status $status"
    tail -n 5 "$results/$program.txt" || true
    failures=$((failures + 1))
    continue
  fi
  /usr/bin/python3 embedded/check.py compare "$program" "$results/$program.ref" \
    "$results/$program.txt" || failures=$((failures + 1))
done

echo "== sizes, stack, instructions per step, budgets"
if [ "$failures" -eq 0 ]; then
  /usr/bin/python3 embedded/check.py report "$build" "$results" || failures=$((failures + 1))
fi

echo "== embedded/run.sh took $(($(date +%s) - start)) s"
if [ "$failures" -ne 0 ]; then
  echo "== $failures check(s) failed"
  exit 1
fi
echo "== firmware checks passed"
