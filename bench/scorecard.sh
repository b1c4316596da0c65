#!/usr/bin/env bash
# The performance issue's five targets in one sitting (docs/performance.md, "Where the five
# targets stand"). Runs, in this order:
#   bench/host_check: how fast a cache line goes between the two vCPUs (read with target 2)
#   the default triaxial scene at 2 threads        (target 4)
#   bench/compare_peers.sh                          (target 1: ours, LIGGGHTS, LAMMPS)
#   bench/scaling_sizes.sh at 4k and 16k, then 64k and 256k   (target 3)
#   bench/thread_efficiency.sh on the 16k scene     (target 2)
# and prints the scorecard: each target's figures and whether they meet it. Target 5 (accuracy)
# is the test suite's: run ctest. About 20 minutes with the peers installed; nothing else
# should run meanwhile.
#   bench/scorecard.sh [BUILD_DIR]
# Every run's output is kept in WORK (default /tmp/scorecard). For a smoke run: STEPS=N (all
# step counts), HOST_ROUND_TRIPS=N (host_check's count), TRIAXIAL=SCENE, SMALL_SIZES /
# LARGE_SIZES (empty to skip), CONFIGS and PAIRS, which go to the scripts above.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$(cd "${1:-$ROOT/build}" && pwd)
WORK=$(mkdir -p "${WORK:-/tmp/scorecard}" && cd "${WORK:-/tmp/scorecard}" && pwd)
TRIAXIAL=${TRIAXIAL:-$ROOT/scenes/triaxial/mono-periodic.toml}
SMALL_SIZES=${SMALL_SIZES-"4000 16000"}
LARGE_SIZES=${LARGE_SIZES-"64000 256000"}
stamp() { echo "$(date +%T) $*" >&2; }

if [ -x "$BUILD/bin/host_check" ]; then  # built with the bench programs (DEM_BUILD_BENCH)
  stamp "bench/host_check"
  "$BUILD/bin/host_check" ${HOST_ROUND_TRIPS:-} > "$WORK/host.txt"
else
  echo "host_check: not built in $BUILD" > "$WORK/host.txt"
fi
stamp "the default triaxial scene ($TRIAXIAL)"
"$BUILD/bin/dem" run "$TRIAXIAL" --out "$WORK/triaxial" --overwrite --threads 2 --quiet
stamp "bench/compare_peers.sh"
REPS=${REPS:-3} LOGS=$WORK/peers "$ROOT/bench/compare_peers.sh" "$BUILD" > "$WORK/peers.txt"
: > "$WORK/sizes.txt"
if [ -n "$SMALL_SIZES" ]; then
  stamp "bench/scaling_sizes.sh $SMALL_SIZES"
  STEPS=${STEPS:-10000} THREADS="1 2" SIZES=$SMALL_SIZES WORK=$WORK/sizes \
    "$ROOT/bench/scaling_sizes.sh" "$BUILD" >> "$WORK/sizes.txt"
fi
if [ -n "$LARGE_SIZES" ]; then
  stamp "bench/scaling_sizes.sh $LARGE_SIZES"
  STEPS=${STEPS:-1000} THREADS="1 2" SIZES=$LARGE_SIZES WORK=$WORK/sizes \
    "$ROOT/bench/scaling_sizes.sh" "$BUILD" >> "$WORK/sizes.txt"
fi
stamp "bench/thread_efficiency.sh"
PAIRS=${PAIRS:-8} STEPS=${STEPS:-3000} WORK=$WORK/efficiency \
  "$ROOT/bench/thread_efficiency.sh" "$ROOT/scenes/bench/peer-16k.toml" "$BUILD" > "$WORK/efficiency.txt"
stamp "done; outputs in $WORK"
/usr/bin/python3 "$ROOT/bench/scorecard.py" "$WORK"
