#!/usr/bin/env bash
# Parallel efficiency from 1 to 2 threads (the performance issue, target 2) on a host whose
# speed drifts by tens of percent within minutes: PAIRS back-to-back pairs of runs of the
# same scene, the 1-thread run and the 2-thread run of a pair taken within seconds of each
# other (the order alternating from pair to pair), so that each pair sees the same host. Prints
# each pair's efficiency t1 / (2 t2) from the step loop's wall time, then the median and the
# range over the pairs, and the efficiency of the medians.
#   PAIRS=8 STEPS=3000 bench/thread_efficiency.sh [SCENE] [BUILD_DIR]
# SCENE defaults to the 16k peer scene; STEPS overrides its step count (0: the scene's own).
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SCENE=${1:-$ROOT/scenes/bench/peer-16k.toml}
BUILD=${2:-$ROOT/build}
PAIRS=${PAIRS:-8}
STEPS=${STEPS:-3000}
WORK=${WORK:-/tmp/thread-efficiency}
mkdir -p "$WORK"
[ -f "$SCENE" ] || { echo "thread_efficiency: scene $SCENE not found" >&2; exit 2; }
scene=$WORK/scene.toml
# The scene's relative paths are resolved from its own folder: rewrite them as absolute.
dir=$(cd "$(dirname "$SCENE")" && pwd)
sed -e "s#^file = \"\([^/][^\"]*\)\"#file = \"$dir/\1\"#" "$SCENE" > "$scene"
[ "$STEPS" != 0 ] && sed -i "s/^steps = .*/steps = $STEPS/" "$scene"
: > "$WORK/runs.txt"
for p in $(seq "$PAIRS"); do
  order="1 2"
  [ $((p % 2)) = 0 ] && order="2 1"
  for t in $order; do
    "$BUILD/bin/dem" run "$scene" --out "$WORK/run_t$t" --overwrite --threads "$t" --quiet
    /usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print($p, $t, s['wall_seconds'])" \
      "$WORK/run_t$t/summary.json" >> "$WORK/runs.txt"
  done
done
/usr/bin/python3 - "$WORK/runs.txt" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    p, t, w = line.split()
    runs.setdefault(int(p), {})[int(t)] = float(w)
print("| pair | 1 thread [s] | 2 threads [s] | efficiency |")
print("|---|---|---|---|")
eff = []
for p in sorted(runs):
    t1, t2 = runs[p][1], runs[p][2]
    eff.append(t1 / (2 * t2))
    print(f"| {p} | {t1:.2f} | {t2:.2f} | {100 * eff[-1]:.0f}% |")
m1 = statistics.median(r[1] for r in runs.values())
m2 = statistics.median(r[2] for r in runs.values())
print(f"\nmedian of the pairs' efficiencies: {100 * statistics.median(eff):.0f}% "
      f"(range {100 * min(eff):.0f}-{100 * max(eff):.0f}%); "
      f"efficiency of the medians: {100 * m1 / (2 * m2):.0f}% ({m1:.2f} s / {m2:.2f} s)")
PY
