#!/usr/bin/env bash
# Runs this engine and the peer codes (LAMMPS granular and gran/hertz/history, LIGGGHTS when
# installed: Debian packages lammps, liggghts, openmpi-bin) on the peer scenes of
# ../shared/bench/peers.md, alternating, REPS repeats (the repeat loop outermost so that
# drifts of this shared machine spread over every configuration), then prints a table of
# median loop times, particle-steps per second and the ratios to ours.
#   REPS=3 SIZES="4000 16000" bench/compare_peers.sh [BUILD_DIR]
# STEPS=N overrides the step counts (smoke tests only: the peers' figures use 30000 / 10000).
# SIZES may also name the larger boxes of the size table (64000, 256000: bench/size_box.py,
# the 16k packing copied side by side, with its data file and top wall written for the peers;
# 2000 and 1000 steps), so that the peers' cost against size is measured beside ours.
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
SHARED=$ROOT/../shared/bench
LOGS=$(mkdir -p "${LOGS:-/tmp/compare-peers}" && cd "${LOGS:-/tmp/compare-peers}" && pwd)
# The table is made from every log in LOGS: clear the runs of earlier sittings, so that a
# configuration left out of this one does not show old figures.
rm -rf "${LOGS:?}"/*_N*_r*
REPS=${REPS:-3}
SIZES=${SIZES:-"4000 16000"}
MPIRUN="mpirun --allow-run-as-root -np 2"
export OMP_NUM_THREADS=1
configs="ours_t1 ours_t2"
if [ -n "${CONFIGS:-}" ]; then configs=$CONFIGS; fi
[ -z "${CONFIGS:-}" ] && command -v lmp >/dev/null && configs="$configs lammps-granular_np1 lammps-granular_np2 lammps-granhh_np1 lammps-granhh_np2"
[ -z "${CONFIGS:-}" ] && command -v liggghts >/dev/null && configs="$configs liggghts_np1 liggghts_np2"
steps_for() {
  [ -n "${STEPS:-}" ] && { echo "$STEPS"; return; }
  case $1 in 4000) echo 30000 ;; 16000) echo 10000 ;; 64000) echo 2000 ;; *) echo 1000 ;; esac
}
scene_for() {
  case $1 in
    4000) echo "$ROOT/scenes/bench/peer-4k.toml" ;; 16000) echo "$ROOT/scenes/bench/peer-16k.toml" ;;
    *) /usr/bin/python3 "$ROOT/bench/size_box.py" "$1" "$LOGS/box" "$(steps_for "$1")" --peers ;;
  esac
}
packing_for() {  # the peers' data file and top wall, without their extension
  case $1 in 4000|16000) echo "$SHARED/packings/packing_N$1" ;; *) echo "$LOGS/box/packing_$1" ;; esac
}
declare -A scene  # each size's scene, the larger boxes written once, before the runs
for N in $SIZES; do scene[$N]=$(scene_for "$N") || exit 2; done
for rep in $(seq 1 "$REPS"); do
  for N in $SIZES; do
    P=$(packing_for "$N")
    S=$(steps_for "$N")
    for cfg in $configs; do
      L=$LOGS/${cfg}_N${N}_r${rep}
      case $cfg in
        ours_t1|ours_t2)
          # The peer scenes get STEPS here; the boxes were written with their steps (steps_for)
          # and sit beside their packings.
          sc=${scene[$N]}
          if [ -n "${STEPS:-}" ] && [ "$sc" != "$LOGS/box/scene_$N.toml" ]; then sed "s/^steps = .*/steps = $S/; s|file = \"../../../shared|file = \"$ROOT/../shared|" "$sc" > "$L.toml"; sc=$L.toml; fi
          OMP_NUM_THREADS= "$BUILD/bin/dem" run "$sc" --threads "${cfg#ours_t}" --out "$L.run" --overwrite --quiet > "$L.log" 2>&1 ;;
        lammps-granular_np1) (cd "$SHARED/inputs/lammps" && lmp -in in.triax -var data "$P.data" -var nsteps "$S" -log "$L.log" -screen none) ;;
        lammps-granular_np2) (cd "$SHARED/inputs/lammps" && $MPIRUN lmp -in in.triax -var data "$P.data" -var nsteps "$S" -log "$L.log" -screen none) ;;
        lammps-granhh_np1) (cd "$SHARED/inputs/lammps" && lmp -in in.triax_hh -var data "$P.data" -var nsteps "$S" -log "$L.log" -screen none) ;;
        lammps-granhh_np2) (cd "$SHARED/inputs/lammps" && $MPIRUN lmp -in in.triax_hh -var data "$P.data" -var nsteps "$S" -log "$L.log" -screen none) ;;
        liggghts_np1) (cd "$SHARED/inputs/liggghts" && liggghts -in in.triax -var data "$P.data" -var stl "${P}_top.stl" -var nsteps "$S" -log "$L.log" -screen "$L.screen") ;;
        liggghts_np2) (cd "$SHARED/inputs/liggghts" && $MPIRUN liggghts -in in.triax -var data "$P.data" -var stl "${P}_top.stl" -var nsteps "$S" -log "$L.log" -screen "$L.screen") ;;
      esac
      echo "$(date +%T) rep $rep N $N $cfg steps $S rc $?"
    done
  done
done
/usr/bin/python3 "$ROOT/bench/summarize_peers.py" "$LOGS"
