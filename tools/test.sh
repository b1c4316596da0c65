#!/usr/bin/env bash
# The whole test suite: installs and builds what is missing (tools/bootstrap.sh), runs the
# Release build's tests, then the same tests built with AddressSanitizer and
# UndefinedBehaviorSanitizer (a Debug build in build-asan; any sanitizer report fails).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/bootstrap.sh build
ctest --test-dir build --output-on-failure -j2
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DDEM_SANITIZE=ON \
  -DDEM_BUILD_BENCH=OFF >/dev/null
ninja -C build-asan
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 ctest --test-dir build-asan --output-on-failure -j2 --timeout 900
