#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, AddressSanitizer and UBSan (build-fuzz/) and runs
# the three side by side from their seed corpora (fuzz/corpus/); fails on any crash,
# sanitizer report, leak, timeout or out-of-memory. A failing input is left in
# build-fuzz/crash-TARGET-*; replay it with build-fuzz/bin/fuzz_TARGET FILE.
#
#   tools/fuzz.sh --ci      the test suite's run: a fixed seed and a fixed number of inputs
#                           per target from the committed seeds only, so that it does the same
#                           work on every machine (about a minute here) and a clean run here
#                           is a clean run in CI.
#   tools/fuzz.sh SECONDS   exploratory: random seeds for SECONDS each; what it finds grows
#                           build-fuzz/corpus/ across runs. Crashes it finds belong in
#                           fuzz/corpus/TARGET/regression_* once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-60}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDEM_FUZZ=ON \
  -DCGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE=TRUE \
  -DDEM_BUILD_TESTS=OFF -DDEM_BUILD_BENCH=OFF -DDEM_NATIVE=OFF >/tmp/dem-fuzz-cmake.log 2>&1 || { cat /tmp/dem-fuzz-cmake.log; exit 1; }
ninja -C build-fuzz fuzz_scene fuzz_particles fuzz_dump
declare -A runs=([scene]=50000 [particles]=150000 [dump]=50000)
pids=()
for t in scene particles dump; do
  rm -f build-fuzz/crash-$t-*
  if [ "$mode" = "--ci" ]; then
    work=build-fuzz/ci-corpus/$t  # starts empty each time: only the committed seeds count
    rm -rf "$work"
    budget=(-seed=1 -runs="${runs[$t]}")
  else
    work=build-fuzz/corpus/$t
    budget=(-max_total_time="$mode")
  fi
  mkdir -p "$work"
  build-fuzz/bin/fuzz_$t "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
    -max_len=16384 -print_final_stats=1 -artifact_prefix="build-fuzz/crash-$t-" \
    "$work" "fuzz/corpus/$t" > "build-fuzz/fuzz_$t.log" 2>&1 &
  pids+=($!)
done
status=0
for k in 0 1 2; do wait "${pids[$k]}" || status=1; done
for t in scene particles dump; do
  n=$(grep -o "stat::number_of_executed_units: [0-9]*" "build-fuzz/fuzz_$t.log" | tr -dc 0-9)
  secs=$(grep -o "Done [0-9]* runs in [0-9]* second" "build-fuzz/fuzz_$t.log" | awk '{print $5}')
  echo "fuzz_$t: ${n:-?} inputs in ${secs:-?} s"
  if ls build-fuzz/crash-$t-* >/dev/null 2>&1; then
    grep -E "ERROR|SUMMARY|Test unit written" "build-fuzz/fuzz_$t.log" | head -5
    echo "fuzz_$t: FAILED, inputs: $(ls build-fuzz/crash-$t-*)"
    status=1
  fi
done
[ $status -eq 0 ] || { echo "fuzzing: FAILED (logs in build-fuzz/fuzz_*.log)"; exit 1; }
echo "fuzzing: no crash"
