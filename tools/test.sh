#!/usr/bin/env bash
# The whole test suite: installs and builds what is missing (tools/bootstrap.sh), runs the
# Release build's tests, then the same tests built with AddressSanitizer and
# UndefinedBehaviorSanitizer (a Debug build in build-asan; any sanitizer report fails), the
# threaded kernels under ThreadSanitizer and the three fuzz targets (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/bootstrap.sh build
ctest --test-dir build --output-on-failure -j2
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDEM_SANITIZE=ON \
  -DDEM_BUILD_BENCH=OFF >/dev/null
ninja -C build-asan
# The long runs (label "long": 10^5-10^6 steps) are left to the Release build.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 ctest --test-dir build-asan --output-on-failure -j2 --timeout 900 \
  -LE long
# ThreadSanitizer (with LLVM's Archer OpenMP tool) over the threaded kernels' tests.
tools/tsan.sh
# libFuzzer: the scene parser, the particle-file reader and the dump reader (fixed seed and
# input count, about a minute).
tools/fuzz.sh --ci
