#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, AddressSanitizer and UBSan (build-fuzz/) and runs
# each from its seed corpus (fuzz/corpus/) for SECONDS (default 60, the three side by side);
# fails on any crash, sanitizer report, leak, timeout or out-of-memory. A failing input is
# left in build-fuzz/crash-TARGET-*; replay it with build-fuzz/bin/fuzz_TARGET FILE.
# Usage: tools/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDEM_FUZZ=ON \
  -DCGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE=TRUE \
  -DDEM_BUILD_TESTS=OFF -DDEM_BUILD_BENCH=OFF -DDEM_NATIVE=OFF >/tmp/dem-fuzz-cmake.log 2>&1 || { cat /tmp/dem-fuzz-cmake.log; exit 1; }
ninja -C build-fuzz fuzz_scene fuzz_particles fuzz_dump
# The three run side by side (each is single-threaded), each for SECONDS.
pids=()
for t in scene particles dump; do
  work=build-fuzz/corpus/$t  # grows with what the fuzzer finds; the seeds stay in fuzz/
  mkdir -p "$work"
  rm -f build-fuzz/crash-$t-*
  build-fuzz/bin/fuzz_$t -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -max_len=16384 -print_final_stats=1 -artifact_prefix="build-fuzz/crash-$t-" \
    "$work" "fuzz/corpus/$t" > "build-fuzz/fuzz_$t.log" 2>&1 &
  pids+=($!)
done
status=0
for k in 0 1 2; do wait "${pids[$k]}" || status=1; done
for t in scene particles dump; do
  runs=$(grep -o "stat::number_of_executed_units: [0-9]*" "build-fuzz/fuzz_$t.log" | tr -dc 0-9)
  echo "fuzz_$t: ${secs} s, ${runs:-?} inputs"
  if ls build-fuzz/crash-$t-* >/dev/null 2>&1; then
    grep -E "ERROR|SUMMARY|Test unit written" "build-fuzz/fuzz_$t.log" | head -5
    echo "fuzz_$t: FAILED, inputs: $(ls build-fuzz/crash-$t-*)"
    status=1
  fi
done
[ $status -eq 0 ] || { echo "fuzzing: FAILED (logs in build-fuzz/fuzz_*.log)"; exit 1; }
echo "fuzzing: no crash"
