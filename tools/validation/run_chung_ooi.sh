#!/bin/sh
# Runs the Chung & Ooi (2011) impact benchmarks and makes their figures (docs/validation.md).
#
#   tools/validation/run_chung_ooi.sh [--update-doc] [BUILD_DIR [OUT_DIR]]
#
# BUILD_DIR:    a configured and built tree with bin/chung_ooi (default /work/main/build);
#               this script builds nothing: `ninja -C BUILD_DIR chung_ooi` first.
# OUT_DIR:      where the CSV files and tables.md go (default: a new temporary folder).
# --update-doc: also write the measured tables into docs/validation.md.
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
if [ "$update_doc" = 1 ]; then
  set -- --update-doc "$src/docs/validation.md"
else
  set --
fi
"$python" "$here/plot_chung_ooi.py" "$out" --fig-dir "$src/docs/figures" \
  --tables "$out/tables.md" "$@"

echo "CSV files and tables.md: $out"
echo "figures: $src/docs/figures/chung_ooi_*.png"
