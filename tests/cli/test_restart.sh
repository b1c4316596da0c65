#!/usr/bin/env bash
# Checkpoint, restart and crash safety (docs/reliability.md), on a small triaxial test with
# the membrane, the periodic wedge and the servo and strain-controlled platens all active:
# - a run stopped by SIGTERM and continued in place ends byte-identical to the
#   uninterrupted run (dump, macro.csv, time series, membrane log and cells);
# - the same continued in a new folder, at another thread count;
# - SIGKILL at random moments, several times in a row: every frame written reads back whole,
#   a torn tail is reported, each restart goes on from the last checkpoint and the run
#   completes byte-identical;
# - bad checkpoints and mismatched outputs are refused with a message and exit 2.
source "$(dirname "$0")/harness.sh" "$@"
outputs="dump.bin macro.csv timeseries.csv membrane.csv membrane_cells.csv"
same_outputs() {  # same_outputs DIR: every output equal to the uninterrupted run's
  local f
  for f in $outputs; do
    cmp -s "$tmp/full/$f" "$1/$f" || { echo "  $1/$f differs"; return 1; }
  done
}
wait_for() {  # wait_for FILE: until a running dem has written it (slow sanitizer builds)
  local i
  for i in $(seq 600); do [ -s "$1" ] && return 0; sleep 0.05; done
  return 1
}
scene=$src/tests/data/scenes/restart_triaxial.toml

"$dem" run "$scene" --out "$tmp/full" --threads 1 --quiet
check "uninterrupted run" test -s "$tmp/full/macro.csv"
steps=$(grep '"steps"' "$tmp/full/summary.json" | tr -dc 0-9)

# SIGTERM part way, then continue in place at another thread count.
"$dem" run "$scene" --out "$tmp/term" --threads 2 --quiet & pid=$!
wait_for "$tmp/term/checkpoint.bin"; sleep 0.5; kill -TERM $pid; wait $pid; rc=$?
check "SIGTERM exit 143 (got $rc)" test $rc -eq 143
stopped=$(grep '"steps"' "$tmp/term/summary.json" | tr -dc 0-9)
check "stopped part way ($stopped of $steps)" test "$stopped" -lt "$steps"
cp "$tmp/term/checkpoint.bin" "$tmp/term.ckpt"
"$dem" info "$tmp/term.ckpt" > "$tmp/info"
check "info on a checkpoint names its step" grep -q "step: *$stopped$" "$tmp/info"
cp -r "$tmp/term" "$tmp/term-copy"
"$dem" run "$scene" --restart "$tmp/term/checkpoint.bin" --out "$tmp/term" --threads 1 \
  > "$tmp/log" 2>&1
check "restart in place" grep -q "continuing from .* at step $stopped" "$tmp/log"
check "in place: outputs byte-identical" same_outputs "$tmp/term"
check "in place: same step count" grep -q "\"steps\": $steps," "$tmp/term/summary.json"

# Continue the stopped run in a new folder (copies of its files), leaving it as it was.
"$dem" run "$scene" --restart "$tmp/term-copy/checkpoint.bin" --out "$tmp/new" --threads 2 --quiet
check "new folder: outputs byte-identical" same_outputs "$tmp/new"
check "new folder: the source is untouched" cmp -s "$tmp/term-copy/checkpoint.bin" "$tmp/term.ckpt"
"$dem" run "$scene" --restart "$tmp/term-copy/checkpoint.bin" --out "$tmp/new" 2>"$tmp/err"; rc=$?
check "new folder not empty: refused (exit $rc)" test $rc -eq 2

# SIGKILL at random moments, three times, each time continuing from the last checkpoint.
"$dem" run "$scene" --out "$tmp/kill" --threads 2 --quiet & pid=$!
wait_for "$tmp/kill/checkpoint.bin"
for k in 1 2 3; do
  sleep "0.$((RANDOM % 5 + 2))"; kill -KILL $pid 2>/dev/null; wait $pid 2>/dev/null
  if [ -s "$tmp/kill/dump.bin" ]; then
    "$dem" info "$tmp/kill/dump.bin" > "$tmp/info" 2>&1; rc=$?
    check "kill $k: dump reads back (exit $rc)" test $rc -eq 0
  fi
  check "kill $k: a checkpoint survives" test -s "$tmp/kill/checkpoint.bin"
  "$dem" run "$scene" --restart "$tmp/kill/checkpoint.bin" --out "$tmp/kill" --threads 2 --quiet \
    & pid=$!
done
wait $pid; rc=$?
check "run after three kills completes (exit $rc)" test $rc -eq 0
check "after kills: outputs byte-identical" same_outputs "$tmp/kill"

# A torn last frame (as a kill during a write leaves it) is reported, not fatal to info.
head -c -100 "$tmp/full/dump.bin" > "$tmp/torn.bin"
"$dem" info "$tmp/torn.bin" > "$tmp/info" 2>&1
check "torn tail reported" grep -qi "torn" "$tmp/info"

# Bad checkpoints: each refused with its own message, exit 2, the output folder untouched.
ck=$tmp/term.ckpt
bad() {  # bad NAME FILE PATTERN [extra args]
  local name=$1 file=$2 pattern=$3; shift 3
  cp -r "$tmp/term-copy" "$tmp/b"
  "$dem" run "$scene" --restart "$file" --out "$tmp/b" "$@" 2>"$tmp/err"; local rc=$?
  check "$name: exit 2 (got $rc)" test $rc -eq 2
  check "$name: message" grep -q "$pattern" "$tmp/err"
  check "$name: dump untouched" cmp -s "$tmp/b/dump.bin" "$tmp/term-copy/dump.bin"
  rm -rf "$tmp/b"
}
head -c 1000 "$ck" > "$tmp/short.ckpt"
bad "torn checkpoint" "$tmp/short.ckpt" "checkpoint is torn"
"$dem" info "$tmp/short.ckpt" 2>"$tmp/err"; rc=$?
check "info on a torn checkpoint: exit 2 (got $rc)" test $rc -eq 2
cp "$ck" "$tmp/flip.ckpt"
printf '\xff' | dd of="$tmp/flip.ckpt" bs=1 seek=5000 conv=notrunc status=none
bad "corrupt checkpoint" "$tmp/flip.ckpt" "CRC-32 mismatch"
bad "not a checkpoint" "$tmp/full/macro.csv" "not a dem checkpoint"
printf 'DEMCKPT\0\x09\0\0\0' > "$tmp/ver.ckpt"; head -c 100 /dev/zero >> "$tmp/ver.ckpt"
bad "future version" "$tmp/ver.ckpt" "format version 9"
"$dem" run "$scene" --restart "$ck" 2>"$tmp/err"; rc=$?
check "restart without --out refused (exit $rc)" test $rc -eq 2
check "restart without --out message" grep -q "needs --out" "$tmp/err"
# The output files must be those the checkpoint saw: a dump cut short is refused.
cp -r "$tmp/term-copy" "$tmp/cut"
head -c 1000 "$tmp/term-copy/dump.bin" > "$tmp/cut/dump.bin"
"$dem" run "$scene" --restart "$tmp/cut/checkpoint.bin" --out "$tmp/cut" 2>"$tmp/err"; rc=$?
check "short dump refused (exit $rc)" test $rc -eq 2
check "short dump message" grep -q "dump.bin: has 1000 bytes, the checkpoint needs" "$tmp/err"
# A checkpoint of another scene (different particles) is refused by name.
"$dem" run "$src/tests/data/scenes/small_box.toml" --restart "$ck" --out "$tmp/other" 2>"$tmp/err"
rc=$?
check "other scene refused (exit $rc)" test $rc -eq 2
check "other scene message" grep -q "checkpoint of scene 'restart-test'" "$tmp/err"

finish
