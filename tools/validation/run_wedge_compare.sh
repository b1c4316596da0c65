#!/usr/bin/env bash
# Runs scenes/examples/wedge-quadrant.toml and wedge-full.toml and compares them
# (docs/validation.md, "Periodic wedge against the full cylinder").
# usage: tools/validation/run_wedge_compare.sh [--update-doc] [BUILD_DIR [OUT_DIR]]
set -euo pipefail
cd "$(dirname "$0")/../.."
update=""
[ "${1:-}" = "--update-doc" ] && { update="--update-doc"; shift; }
build=${1:-build}
out=${2:-$(mktemp -d)}
for v in quadrant full; do
  "$build/bin/dem" run "scenes/examples/wedge-$v.toml" --out "$out/wedge-$v" --overwrite --quiet
done
/usr/bin/python3 tools/validation/wedge_compare.py "$out/wedge-quadrant" "$out/wedge-full" $update
