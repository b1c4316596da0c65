#!/usr/bin/env bash
# The triaxial validation (issue 5): runs the scenes of scenes/triaxial/ (all, or those named)
# into RUNS (default out/validation), then writes the report section of docs/validation.md
# and its figures (tools/validation/triaxial_report.py). On this 2-core machine (22 December
# 2026): 1.7-2.1 minutes per 4,000-sphere run, 4.3 for the 10,000-sphere quadrant, 7.2 for the
# full cylinder, 45 minutes for the 22 scenes.
#   tools/validation/run_triaxial.sh [scene-name ...]        e.g. mono-periodic poly-periodic
# A scene whose run folder already has summary.json is not run again (delete it to redo).
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${RUNS:-out/validation}
dem=${DEM:-build/bin/dem}
mkdir -p "$runs"
if (($#)); then names=("$@"); else
  names=(mono-periodic poly-periodic walls-fbd0 walls-fbd0.096 walls-fbd0.228 fbb-0.178 fbb-0.268
         fbd-0 fbd-0.05 fbd-0.1 fbd-0.3 mono-periodic-dense mono-periodic-3000kpa
         mono-periodic-dense-3000kpa poly-periodic-dense-3000kpa mono-periodic-10k mono-cylinder
         mono-periodic-band poly-periodic-band)
  # Also written, not run by default: mono-cylinder-band, walls-fbd{0,0.096,0.228}-band,
  # walls-fbd{0,0.096,0.228}-friction.
fi
for n in "${names[@]}"; do
  if [ -f "$runs/$n/summary.json" ]; then echo "== $n: done before ($runs/$n)"; continue; fi
  echo "== $n"
  "$dem" run "scenes/triaxial/$n.toml" --out "$runs/$n" --overwrite > "$runs/$n.log" 2>&1 || {
    echo "run_triaxial: $n failed, see $runs/$n.log"; exit 1; }
  grep -E "consolidation|shearing|done:" "$runs/$n.log" | sed 's/^/   /'
done
/usr/bin/python3 tools/validation/triaxial_report.py "$runs" --doc docs/validation.md \
  --figures docs/figures
