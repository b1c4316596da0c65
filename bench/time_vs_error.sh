#!/usr/bin/env bash
# Run time against error (issue 8 §1): runs bench/time_vs_error (build it first:
# ninja -C build time_vs_error) and plots the Pareto fronts.
#
#   bench/time_vs_error.sh [CSV [PNG]]
#
# Writes docs/figures/time_vs_error.csv and docs/figures/time_vs_error.png by default; the
# whole sweep takes a few minutes on one core (docs/time_vs_error.md). BUILD_DIR (default
# build) names the build folder, PYTHON (default /usr/bin/python3) the interpreter.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
python=${PYTHON:-/usr/bin/python3}
csv=${1:-$root/docs/figures/time_vs_error.csv}
png=${2:-${csv%.csv}.png}
exe=$build/bin/time_vs_error
if [[ ! -x $exe ]]; then
  echo "time_vs_error.sh: $exe not found; build it with: ninja -C $build time_vs_error" >&2
  exit 1
fi
mkdir -p "$(dirname "$csv")" "$(dirname "$png")"
start=$(date +%s)
# One thread (the program sets it too); the CSV is written to a temporary file first so that
# a failed sweep leaves the previous one in place.
OMP_NUM_THREADS=1 "$exe" --out "$csv.tmp"
mv "$csv.tmp" "$csv"
"$python" "$root/bench/plot_time_vs_error.py" "$csv" "$png"
echo "time_vs_error.sh: $csv, $png ($(($(date +%s) - start)) s)"
