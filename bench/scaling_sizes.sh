#!/usr/bin/env bash
# Cost per particle-step against size (the performance issue, target 3): the 16k peer
# packing replicated into 64k and 256k boxes (copies side by side, every other one mirrored;
# the walls between copies removed), the 4k and 16k peer scenes as they are; each run at 1 and
# 2 threads for STEPS steps; prints a table of particle-steps/s, ns per particle-step,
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
PACK=$ROOT/../shared/bench/packings
scene_for() {  # scene_for N: writes the scene for N spheres, prints its path
  local n=$1 s=$WORK/scene_$1.toml reps=1 nx=1 ny=1 nz=1
  case $n in
    4000) src=$PACK/packing_N4000.xyzr; L=$(grep -m1 -A1 'name = "x_high"' "$ROOT/scenes/bench/peer-4k.toml" | tail -1 | sed 's/.*\[\([^,]*\),.*/\1/') ;;
    *) src=$PACK/packing_N16000.xyzr; L=0.11913143646209154
       case $n in 16000) ;; 64000) nx=2; ny=2 ;; 256000) nx=4; ny=4 ;; 1024000) nx=8; ny=8 ;;
         *) echo "size $n: not one of 4000 16000 64000 256000 1024000" >&2; exit 2 ;; esac ;;
  esac
  /usr/bin/python3 - "$src" "$WORK/packing_$n.xyzr" "$L" $nx $ny $nz <<'PY'
import sys
src, dst, L, nx, ny, nz = sys.argv[1], sys.argv[2], float(sys.argv[3]), *map(int, sys.argv[4:7])
rows = [l.split() for l in open(src) if l.strip() and not l.startswith('#')]
# Copy c of a coordinate: mirrored in odd copies, so that each seam is a wall layer facing
# its own mirror image (spheres that touched the wall now touch their images; translated
# copies would put two unrelated wall layers face to face, which overlap and unjam).
def mirror(u, c):
    return c * L + u if c % 2 == 0 else (c + 1) * L - u
with open(dst, 'w') as f:
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                for x, y, z, r in rows:
                    f.write(f"{mirror(float(x), i):.12e} {mirror(float(y), j):.12e} "
                            f"{mirror(float(z), k):.12e} {r}\n")
PY
  local Lx Ly Lz
  Lx=$(/usr/bin/python3 -c "print(repr($L * $nx))"); Ly=$(/usr/bin/python3 -c "print(repr($L * $ny))")
  Lz=$(/usr/bin/python3 -c "print(repr($L * $nz))")
  cat > "$s" <<TOML
[scene]
name = "scaling-$n"
[simulation]
steps = $STEPS
dt = 5.0e-7
skin = 3.75e-4
[[material]]
name = "steel"
youngs_modulus = 2.02e11
poisson_ratio = 0.28
density = 7800.0
[contact]
friction = 0.096
restitution = 0.5
[particles]
file = "packing_$n.xyzr"
material = "steel"
[[wall]]
name = "x_low"
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "steel"
[[wall]]
name = "x_high"
point = [$Lx, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
material = "steel"
[[wall]]
name = "y_low"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "steel"
[[wall]]
name = "y_high"
point = [0.0, $Ly, 0.0]
normal = [0.0, -1.0, 0.0]
material = "steel"
[[wall]]
name = "bottom"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[wall]]
name = "top"
point = [0.0, 0.0, $Lz]
normal = [0.0, 0.0, -1.0]
material = "steel"
velocity = [0.0, 0.0, -0.01]
TOML
  echo "$s"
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
