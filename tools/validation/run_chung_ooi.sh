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
  # Every impact of tests 5 and 6 as chung_ooi ran it (its inputs, plane_impacts.csv), run
  # for twice its contact steps; the velocity and spin afterwards go to test5_liggghts.csv or
  # test6_liggghts.csv as "LABEL,vx,vy,vz,wx,wy,wz", in the order of test5.csv and test6.csv.
  echo "material,vx,vy,vz,wx,wy,wz" > "$out/test5_liggghts.csv"
  echo "omega_in,vx,vy,vz,wx,wy,wz" > "$out/test6_liggghts.csv"
  tail -n +2 "$out/plane_impacts.csv" > "$work/runs"
  while IFS=, read -r test label r young nu rho e mu vx vz wx dt steps; do
    rm -f "$work/row.txt"
    (cd "$work" && "$liggghts" -in "$here/liggghts/in.chung_ooi_wall" -var r "$r" \
      -var young "$young" -var poisson "$nu" -var density "$rho" -var e "$e" -var mu "$mu" \
      -var vx "$vx" -var vz "$vz" -var wx "$wx" -var dt "$dt" \
      -var steps "$(awk -v n="$steps" 'BEGIN { printf "%d", 2 * n }')" \
      -var out "$work/row.txt" -log none -screen none)
    [ -s "$work/row.txt" ] || { echo "run_chung_ooi.sh: LIGGGHTS wrote no result for test $test, $label" >&2; exit 1; }
    echo "$label,$(tr ' ' ',' < "$work/row.txt")" >> "$out/test${test}_liggghts.csv"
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
