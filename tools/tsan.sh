#!/usr/bin/env bash
# ThreadSanitizer over the threaded kernels: clang with -fsanitize=thread, LLVM's OpenMP
# runtime and its Archer tool (libomp-14-dev), which tells TSan about OpenMP's barriers and
# reductions so that only real races are reported. Runs the tests that drive every parallel
# loop at 1, 2 and 4 threads (pair, wall, gather and integration loops, the neighbour build,
# the periodic ghosts); any report fails (docs/reliability.md).
# Usage: tools/tsan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
archer=/usr/lib/llvm-14/lib/libarcher.so
[ -f "$archer" ] || { echo "tsan: $archer missing (apt-get install libomp-14-dev)"; exit 1; }
CC=clang CXX=clang++ cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDEM_TSAN=ON -DDEM_BUILD_BENCH=OFF -DDEM_NATIVE=OFF \
  -DCGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE=TRUE >/tmp/dem-tsan-cmake.log 2>&1 \
  || { cat /tmp/dem-tsan-cmake.log; exit 1; }
ninja -C build-tsan test_determinism test_wedge test_membrane
export OMP_TOOL_LIBRARIES=$archer
export ARCHER_OPTIONS="verbose=1"
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 ignore_noninstrumented_modules=1"
build-tsan/bin/test_determinism
build-tsan/bin/test_wedge --gtest_filter='*Thread*'
build-tsan/bin/test_membrane --gtest_filter='*AcrossThreadCounts*'
echo "tsan: no data race reported"
