#!/usr/bin/env bash
# A triaxial scene's peaks against the specimen's initial void ratio (issue 5;
# docs/validation.md, "The peaks against the initial void ratio"). For each generation target
# in TARGETS it makes a copy of the scene's specimen spec (the [particles] file's .toml
# beside it, e.g. scenes/triaxial/specimens/mono-quadrant.toml) with that void_ratio (the
# sphere count follows from it, as in the spec), generates the specimen and shears it with a
# copy of the scene (no dump), then prints tools/validation/e0_sweep.py's table over these
# runs and RUNS/NAME when it exists, and draws FIGURE.
#   TARGETS="0.610 0.605 0.600 0.595" tools/validation/run_e0_sweep.sh [scene-name]
# SEEDS="2 3" adds, for each target, specimens generated from those seeds besides the spec's
# own (runs NAME-eE-sS): the scatter between specimens of one target.
# The scene name defaults to mono-periodic; FIGURE to docs/figures/triaxial_e0_sweep.png for
# it, docs/figures/triaxial_e0_sweep_NAME.png for another. About 3-5 minutes per target on 2
# cores (generation 1-3 minutes, shearing 2). Runs go to RUNS/e0-sweep/NAME-eE and are not
# redone when their summary.json exists.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${RUNS:-out/validation}
dem=${DEM:-build/bin/dem}
targets=${TARGETS-"0.610 0.605 0.600 0.595"}  # set but empty: no sweep runs
seeds=${SEEDS:-}
base=${1:-mono-periodic}
default_figure=docs/figures/triaxial_e0_sweep.png
[ "$base" = mono-periodic ] || default_figure=docs/figures/triaxial_e0_sweep_$base.png
figure=${FIGURE:-$default_figure}
scene=scenes/triaxial/$base.toml
[ -f "$scene" ] || { echo "run_e0_sweep: no scene $scene" >&2; exit 2; }
particles=$(sed -n 's/^file = "\(specimens\/[^"]*\.xyzr\)"$/\1/p' "$scene" | head -1)
[ -n "$particles" ] || { echo "run_e0_sweep: $scene: no [particles] file = \"specimens/....xyzr\"" >&2; exit 2; }
spec=scenes/triaxial/${particles%.xyzr}.toml
[ -f "$spec" ] || { echo "run_e0_sweep: no specimen spec $spec for $scene" >&2; exit 2; }
work=$runs/e0-sweep
mkdir -p "$work"
dirs=()
[ -f "$runs/$base/summary.json" ] && dirs+=("$runs/$base")
grep -q '^void_ratio = ' "$spec" || { echo "run_e0_sweep: $spec: no void_ratio key" >&2; exit 2; }
[ -z "$seeds" ] || grep -q '^seed = ' "$spec" || {
  echo "run_e0_sweep: $spec: no seed key (SEEDS=\"$seeds\")" >&2; exit 2; }
for e in $targets; do
  for seed in "" $seeds; do  # "": the spec's own seed
    name=${base%-periodic}-e$e${seed:+-s$seed}
    out=$work/$name
    dirs+=("$out")
    if [ -f "$out/summary.json" ]; then echo "== $name: done before ($out)"; continue; fi
    sed -e "s/^void_ratio = .*/void_ratio = $e/" ${seed:+-e "s/^seed = .*/seed = $seed/"} \
      "$spec" > "$work/$name-spec.toml"
    echo "== $name: dem generate"
    "$dem" generate "$work/$name-spec.toml" --out "$work/$name.xyzr" --overwrite \
      > "$work/$name-generate.log" 2>&1 || {
      echo "run_e0_sweep: generation of $name failed, see $work/$name-generate.log" >&2; exit 1; }
    # The scene with the new specimen and no dump; everything else as the default scene.
    sed -e "s|^file = \"$particles\"|file = \"$(realpath "$work/$name.xyzr")\"|" \
      -e "s/^name = \"$base\"/name = \"$name\"/" -e "s/^dump_interval = .*/dump_interval = 0/" \
      -e "/^dump_strains/d" "$scene" > "$work/$name.toml"
    echo "== $name: dem run"
    "$dem" run "$work/$name.toml" --out "$out" --overwrite --quiet > "$out.log" 2>&1 || {
      echo "run_e0_sweep: the run of $name failed, see $out.log" >&2; exit 1; }
  done
done
[ ${#dirs[@]} -gt 0 ] || { echo "run_e0_sweep: nothing to tabulate (TARGETS empty, no $runs/$base)" >&2; exit 2; }
paper=mono title="Monodisperse periodic quadrant: peaks against e0"
case $base in poly*) paper=poly title="Polydisperse periodic quadrant ($base): peaks against e0" ;;
  mono-periodic) ;; *) title="$base: peaks against e0" ;; esac
/usr/bin/python3 tools/validation/e0_sweep.py "${dirs[@]}" --figure "$figure" --paper "$paper" \
  --title "$title"
