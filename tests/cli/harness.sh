# Sourced by the CLI test scripts (source harness.sh DEM SOURCE_DIR): the dem binary and the
# source tree from the arguments, a scratch folder $tmp removed on exit, and
# `check NAME COMMAND...`, which counts passes and failures; `finish` reports and sets the
# exit status.
set -u
dem=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
pass=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); else echo "FAILED: $name"; fail=$((fail + 1)); fi
}
finish() {
  echo "$pass passed, $fail failed"
  [ $fail -eq 0 ]
}
