#!/usr/bin/env bash
# Cost per particle-step against size (the performance issue, target 3): the 16k peer
# packing replicated into 64k and 256k boxes (copies side by side, every other one mirrored;
# the walls between copies removed; bench/size_box.py), the 4k and 16k peer packings as they
# are; each run at 1 and 2 threads for STEPS steps; prints a table of particle-steps/s, ns per particle-step,
# the ratio to 4k, and the memory per particle (engine arrays, summary.json) and peak RSS.
#   STEPS=2000 THREADS="1 2" SIZES="4000 16000 64000 256000" bench/scaling_sizes.sh [BUILD]
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
STEPS=${STEPS:-2000}
THREADS=${THREADS:-"1 2"}
SIZES=${SIZES:-"4000 16000 64000 256000"}
WORK=${WORK:-/tmp/scaling-sizes}
mkdir -p "$WORK"
scene_for() {  # scene_for N: writes the box of N spheres (bench/size_box.py), prints its scene
  /usr/bin/python3 "$ROOT/bench/size_box.py" "$1" "$WORK" "$STEPS"
}
printf "| spheres | threads | steps | loop [s] | particle-steps/s | ns per particle-step | vs 4k | bytes/particle (arrays) | peak RSS [MB] |\n"
printf "|---|---|---|---|---|---|---|---|---|\n"
declare -A base
for n in $SIZES; do
  scene=$(scene_for "$n")
  for t in $THREADS; do
    out=$WORK/run_${n}_t$t
    "$BUILD/bin/dem" run "$scene" --out "$out" --overwrite --threads "$t" --quiet
    /usr/bin/python3 - "$out/summary.json" "$n" "$t" "${base[$t]:-}" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); n, t = int(sys.argv[2]), int(sys.argv[3])
ps = s["particle_steps_per_second"]; ref = float(sys.argv[4]) if sys.argv[4] else ps
print(f"| {n} | {t} | {s['steps']} | {s['wall_seconds']:.2f} | {ps:.3e} | {1e9/ps:.1f} | "
      f"{ref/ps:.2f} | {s['memory_bytes_per_particle']:.0f} | {s['peak_rss_bytes']/1e6:.0f} |")
PY
    # An if, not "[ -z ... ] && ...": as the loop's last command, a false test would be the
    # script's exit status (and stop bench/scorecard.sh, which runs under set -e).
    if [ -z "${base[$t]:-}" ]; then
      base[$t]=$(/usr/bin/python3 -c "import json;print(json.load(open('$out/summary.json'))['particle_steps_per_second'])")
    fi
  done
done
