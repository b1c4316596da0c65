#!/usr/bin/env bash
# One run of a size scene of bench/scaling_sizes.sh (run that first: it writes the scenes and
# packings into WORK) with the given binary, and its timing breakdown from summary.json in ns
# per sphere-step; for alternating A/B runs of two builds:
#   for r in 1 2 3; do bench/phase_times.sh /tmp/dem_a 256000 1; bench/phase_times.sh /tmp/dem_b 256000 1; done
set -eu
BIN=$(realpath "$1") N=$2 T=${3:-1}
WORK=${WORK:-/tmp/scaling-sizes}
[ -f "$WORK/scene_$N.toml" ] || { echo "$WORK/scene_$N.toml: missing (run bench/scaling_sizes.sh with SIZES=$N)" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
(cd "$WORK" && "$BIN" run "scene_$N.toml" --out "$OUT" --quiet --threads "$T" > /dev/null)
/usr/bin/python3 - "$OUT/summary.json" "$N" "$(basename "$BIN")" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
n = s["particles"] * s["steps"]
parts = " ".join(f"{k.split()[0]} {v / n * 1e9:.1f}" for k, v in s["timing"].items() if v > 0)
print(sys.argv[2], sys.argv[3], f"total {s['wall_seconds'] / n * 1e9:.1f}", parts)
PY
