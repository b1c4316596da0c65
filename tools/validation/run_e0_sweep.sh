#!/usr/bin/env bash
# The default scene's peaks against the specimen's initial void ratio (issue 5;
# docs/validation.md, "The peaks against the initial void ratio"). For each generation target
# in TARGETS it makes a copy of scenes/triaxial/specimens/mono-quadrant.toml with that
# void_ratio (the sphere count follows from it, as in the spec), generates the specimen and
# shears it with a copy of scenes/triaxial/mono-periodic.toml (no dump), then prints
# tools/validation/e0_sweep.py's table over these runs and RUNS/mono-periodic when it exists,
# and draws docs/figures/triaxial_e0_sweep.png.
#   TARGETS="0.610 0.605 0.600 0.595" tools/validation/run_e0_sweep.sh
# About 3-5 minutes per target on 2 cores (generation 1-3 minutes, shearing 2). Runs go to
# RUNS/e0-sweep/mono-eE and are not redone when their summary.json exists.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${RUNS:-out/validation}
dem=${DEM:-build/bin/dem}
targets=${TARGETS:-"0.610 0.605 0.600 0.595"}
figure=${FIGURE:-docs/figures/triaxial_e0_sweep.png}
spec=scenes/triaxial/specimens/mono-quadrant.toml
scene=scenes/triaxial/mono-periodic.toml
work=$runs/e0-sweep
mkdir -p "$work"
dirs=()
[ -f "$runs/mono-periodic/summary.json" ] && dirs+=("$runs/mono-periodic")
for e in $targets; do
  name=mono-e$e
  out=$work/$name
  dirs+=("$out")
  if [ -f "$out/summary.json" ]; then echo "== e $e: done before ($out)"; continue; fi
  grep -q '^void_ratio = ' "$spec" || { echo "run_e0_sweep: $spec: no void_ratio key" >&2; exit 2; }
  sed "s/^void_ratio = .*/void_ratio = $e/" "$spec" > "$work/$name-spec.toml"
  echo "== e $e: dem generate"
  "$dem" generate "$work/$name-spec.toml" --out "$work/$name.xyzr" --overwrite \
    > "$work/$name-generate.log" 2>&1 || {
    echo "run_e0_sweep: generation for e $e failed, see $work/$name-generate.log" >&2; exit 1; }
  # The scene with the new specimen and no dump; everything else as the default scene.
  sed -e "s|^file = \"specimens/mono-quadrant.xyzr\"|file = \"$(realpath "$work/$name.xyzr")\"|" \
    -e "s/^name = \"mono-periodic\"/name = \"$name\"/" -e "s/^dump_interval = .*/dump_interval = 0/" \
    -e "/^dump_strains/d" "$scene" > "$work/$name.toml"
  grep -q "$name.xyzr" "$work/$name.toml" || {
    echo "run_e0_sweep: $scene: no [particles] file = \"specimens/mono-quadrant.xyzr\"" >&2; exit 2; }
  echo "== e $e: dem run"
  "$dem" run "$work/$name.toml" --out "$out" --overwrite --quiet > "$out.log" 2>&1 || {
    echo "run_e0_sweep: the run for e $e failed, see $out.log" >&2; exit 1; }
done
/usr/bin/python3 tools/validation/e0_sweep.py "${dirs[@]}" --figure "$figure"
