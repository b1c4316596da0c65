#!/usr/bin/env bash
# A/B of two builds on a size scene of bench/scaling_sizes.sh (run that first: it writes the
# scenes and packings into WORK), at 1 thread each, A and B at the same time on one core
# each (taskset), swapping the cores every round. This host's memory system is shared with
# other tenants and drifts by up to 2x within minutes; run side by side, both builds meet
# the same drift, which sequential A/B runs do not (docs/performance.md, 18 December 2026,
# second session). Prints every run (bench/phase_times.sh: ns per sphere-step, total and
# per phase), then the medians per build.
#   STEPS=300 ROUNDS=4 bench/ab_paired.sh 256000 /tmp/dem_a /tmp/dem_b
set -eu
[ $# -eq 3 ] || { echo "usage: [STEPS=N] [ROUNDS=R] $0 SPHERES BIN_A BIN_B" >&2; exit 2; }
N=$1 A=$(realpath "$2") B=$(realpath "$3")
ROUNDS=${ROUNDS:-4}
[ "$(basename "$A")" != "$(basename "$B")" ] || { echo "$A and $B: the builds need different file names (the table names them so)" >&2; exit 2; }
SRC=${WORK:-/tmp/scaling-sizes}
HERE=$(cd "$(dirname "$0")" && pwd)
[ -f "$SRC/scene_$N.toml" ] || { echo "$SRC/scene_$N.toml: missing (run bench/scaling_sizes.sh with SIZES=$N)" >&2; exit 2; }
RUN=$(mktemp -d)
trap 'rm -rf "$RUN"' EXIT
# The scene with STEPS steps when asked (its packing linked, not copied).
ln -s "$SRC/packing_$N.xyzr" "$RUN/packing_$N.xyzr"
if [ -n "${STEPS:-}" ]; then
  sed "s/^steps = .*/steps = $STEPS/" "$SRC/scene_$N.toml" > "$RUN/scene_$N.toml"
else
  cp "$SRC/scene_$N.toml" "$RUN/scene_$N.toml"
fi
for r in $(seq "$ROUNDS"); do
  if [ $((r % 2)) = 1 ]; then ca=0 cb=1; else ca=1 cb=0; fi
  WORK=$RUN taskset -c $ca "$HERE/phase_times.sh" "$A" "$N" 1 > "$RUN/a_$r" &
  WORK=$RUN taskset -c $cb "$HERE/phase_times.sh" "$B" "$N" 1 > "$RUN/b_$r" &
  wait
  cat "$RUN/a_$r" "$RUN/b_$r"
done | tee "$RUN/all"
/usr/bin/python3 - "$RUN/all" <<'PY'
import collections, statistics, sys
runs = collections.defaultdict(lambda: collections.defaultdict(list))
for line in open(sys.argv[1]):
    w = line.split()
    for k, v in zip(w[2::2], w[3::2]):
        runs[w[1]][k].append(float(v))
for build, phases in runs.items():
    print("median", build, " ".join(f"{k} {statistics.median(v):.1f}" for k, v in phases.items()))
PY
