#!/bin/sh
# Runs the Chung & Ooi (2011) impact benchmarks and makes their figures (docs/validation.md).
#
#   tools/validation/run_chung_ooi.sh [--update-doc] [BUILD_DIR [OUT_DIR]]
#
# BUILD_DIR:    a configured and built tree with bin/chung_ooi (default /work/main/build);
#               this script builds nothing: `ninja -C BUILD_DIR chung_ooi` first.
# OUT_DIR:      where the CSV files and tables.md go (default: a new temporary folder).
# --update-doc: also write the measured tables into docs/validation.md.
# With LIGGGHTS installed (Debian's liggghts; LIGGGHTS=path to override, LIGGGHTS=none to
# skip), tests 5 and 6 are also run with it, the same contact model at the same time steps,
# into test5_liggghts.csv and test6_liggghts.csv: the cross-checks of docs/validation.md.
# The PNG figures go to docs/figures/chung_ooi_*.png of this source tree.
# Needs /usr/bin/python3 with numpy and matplotlib (Debian python3-matplotlib).
set -eu

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
update_doc=0
if [ "${1:-}" = "--update-doc" ]; then
  update_doc=1
  shift
fi
build=${1:-/work/main/build}
out=${2:-$(mktemp -d "${TMPDIR:-/tmp}/chung_ooi.XXXXXX")}
prog="$build/bin/chung_ooi"
python=${PYTHON:-/usr/bin/python3}

if [ ! -x "$prog" ]; then
  echo "run_chung_ooi.sh: $prog not found; build it with: ninja -C $build chung_ooi" >&2
  exit 1
fi

# One sphere or two: extra threads only add fork/join overhead.
OMP_NUM_THREADS=${OMP_NUM_THREADS:-1} "$prog" "$out"

liggghts=${LIGGGHTS:-$(command -v liggghts || true)}
if [ -n "$liggghts" ] && [ "$liggghts" != none ]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/chung_ooi_liggghts.XXXXXX")
  # lig CSV LABEL R E2 NU RHO E_N MU VX VZ WX DT STEPS: one impact on the plane, its velocity
  # and spin afterwards appended to CSV as "LABEL,vx,vy,vz,wx,wy,wz".
  lig() {
    rm -f "$work/row.txt"
    (cd "$work" && "$liggghts" -in "$here/liggghts/in.chung_ooi_wall" -var r "$3" -var young "$4" \
      -var poisson "$5" -var density "$6" -var e "$7" -var mu "$8" -var vx "$9" -var vz "${10}" \
      -var wx "${11}" -var dt "${12}" -var steps "${13}" -var out "$work/row.txt" \
      -log none -screen none)
    [ -s "$work/row.txt" ] || { echo "run_chung_ooi.sh: LIGGGHTS wrote no result for $2" >&2; exit 1; }
    echo "$2,$(tr ' ' ',' < "$work/row.txt")" >> "$1"
  }
  # Test 5, as chung_ooi.cpp runs it (its inputs; v_t and dt of each run from test5.csv,
  # columns 2 and 13); E doubled for the rigid plane.
  echo "material,vx,vy,vz,wx,wy,wz" > "$out/test5_liggghts.csv"
  for spec in "steel 4.16e11 0.30 7850" "polyethylene 2.0e9 0.40 1400"; do
    set -- $spec
    awk -F, -v m="$1" '$1 == m { print $2, $13 }' "$out/test5.csv" > "$work/runs"
    while read -r vt dt; do
      lig "$out/test5_liggghts.csv" "$1" 1.0e-5 "$2" "$3" "$4" 1.0 0.3 "$vt" -5.0 0 "$dt" 8000
    done < "$work/runs"
  done
  # Test 6: Al alloy, R = 0.1 m, v_n = 0.2 m/s, e = 0.5, mu = 0.4; spin and dt from test6.csv
  # (columns 1 and 14).
  echo "omega_in,vx,vy,vz,wx,wy,wz" > "$out/test6_liggghts.csv"
  awk -F, 'NR > 1 { print $1, $14 }' "$out/test6.csv" > "$work/runs"
  while read -r w dt; do
    lig "$out/test6_liggghts.csv" "$w" 0.1 1.4e11 0.33 2700 0.5 0.4 0 -0.2 "$w" "$dt" 12000
  done < "$work/runs"
  rm -rf "$work"
  echo "LIGGGHTS runs of tests 5 and 6: $out/test5_liggghts.csv, $out/test6_liggghts.csv"
fi
if [ "$update_doc" = 1 ]; then
  set -- --update-doc "$src/docs/validation.md"
else
  set --
fi
"$python" "$here/plot_chung_ooi.py" "$out" --fig-dir "$src/docs/figures" \
  --tables "$out/tables.md" "$@"

echo "CSV files and tables.md: $out"
echo "figures: $src/docs/figures/chung_ooi_*.png"
