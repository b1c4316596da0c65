#!/usr/bin/env bash
# The specimen's own scatter (issue 5): runs a triaxial scene from SEEDS starts whose every
# centre is moved by up to AMPLITUDE x its radius in each coordinate (uniform, seeded; 1e-6:
# 2.5 nm for r = 2.5 mm), and prints phi'peak with and without area correction per run, their
# mean, standard deviation and range, against the unperturbed run when RUNS holds it. The
# scatter is the resolution of every comparison of one run with another or with the paper.
#   SEEDS="1 2 3" tools/validation/run_scatter.sh [scene-name]     (default mono-periodic)
# About 3.5-5 minutes per 3,850-sphere run on 2 cores; runs go to RUNS/scatter/NAME-seedS and
# are not redone when their summary.json exists. The perturbation is the one of
# bench/time_vs_error.cpp's perturbed_copy (same rule, another random stream).
set -euo pipefail
cd "$(dirname "$0")/../.."
name=${1:-mono-periodic}
runs=${RUNS:-out/validation}
dem=${DEM:-build/bin/dem}
seeds=${SEEDS:-"1 2 3"}
amplitude=${AMPLITUDE:-1e-6}
scene=scenes/triaxial/$name.toml
[ -f "$scene" ] || { echo "run_scatter: no scene $scene" >&2; exit 2; }
work=$runs/scatter
mkdir -p "$work"
for s in $seeds; do
  out=$work/$name-seed$s
  if [ -f "$out/summary.json" ]; then echo "== seed $s: done before ($out)"; continue; fi
  /usr/bin/python3 - "$scene" "$work/$name-seed$s.toml" "$amplitude" "$s" <<'PY'
import os, random, re, sys
scene, dst, amp, seed = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
text = open(scene).read()
section = re.search(r'^\[particles\]\s*$', text, re.M)
m = re.compile(r'^file = "([^"]+)"', re.M).search(text, section.end()) if section else None
if not m:
    sys.exit(f"run_scatter: {scene}: no file key in [particles]")
src = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(scene)), m.group(1)))
pfile = dst[:-5] + ".xyzr"
rng = random.Random(seed)
with open(src) as f, open(pfile, "w") as g:
    for n, line in enumerate(f, 1):
        v = line.split()
        if not v or line.startswith("#"):
            g.write(line)
            continue
        if len(v) != 4:
            sys.exit(f"run_scatter: {src}:{n}: expected 'x y z r', got {line.strip()!r}")
        x, y, z, r = map(float, v)
        a = amp * r
        g.write(" ".join(f"{c + a * rng.uniform(-1, 1):.17g}" for c in (x, y, z)) + f" {v[3]}\n")
text = text.replace(m.group(0), f'file = "{os.path.abspath(pfile)}"', 1)
text = re.sub(r'^name = "([^"]+)"', lambda k: f'name = "{k.group(1)}-seed{seed}"', text, 1, re.M)
open(dst, "w").write(text)
PY
  echo "== seed $s"
  "$dem" run "$work/$name-seed$s.toml" --out "$out" --overwrite --quiet > "$out.log" 2>&1 || {
    echo "run_scatter: seed $s failed, see $out.log"; exit 1; }
done
/usr/bin/python3 - "$runs" "$name" $seeds <<'PY'
import json, os, statistics, sys
runs, name, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
def load(p):
    return json.load(open(p)) if os.path.exists(p) else None
rows = [(f"seed {s}", load(f"{runs}/scatter/{name}-seed{s}/summary.json")) for s in seeds]
missing = [label for label, s in rows if s is None]
if missing:
    sys.exit(f"run_scatter: no summary.json for {', '.join(missing)} in {runs}/scatter")
base = load(f"{runs}/{name}/summary.json")
print(f"| run of {name} | phi'peak, no correction | area corrected | at axial strain | e0 |")
print("|---|---|---|---|---|")
for label, s in ([("unperturbed", base)] if base else []) + rows:
    print(f"| {label} | {s['phi_peak_deg']:.2f}° | {s['phi_peak_area_corrected_deg']:.2f}° | "
          f"{100 * s['phi_peak_axial_strain']:.1f}% | {s['initial_void_ratio']:.4f} |")
all_runs = [s for _, s in rows] + ([base] if base else [])
for key, label in (("phi_peak_deg", "no correction"), ("phi_peak_area_corrected_deg", "corrected")):
    v = [s[key] for s in all_runs]
    sd = statistics.stdev(v) if len(v) > 1 else float("nan")
    print(f"{label}: mean {statistics.mean(v):.2f}°, standard deviation {sd:.2f}°, "
          f"range {min(v):.2f}–{max(v):.2f}° over {len(v)} runs")
PY
