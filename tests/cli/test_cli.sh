#!/usr/bin/env bash
# End-to-end tests of the `dem` command: byte-identical dumps at 1, 2 and 4 threads,
# summary.json keys, refusal to overwrite, and clear errors with non-zero exits.
source "$(dirname "$0")/harness.sh" "$@"
scene=$src/tests/data/scenes/small_box.toml

for t in 1 2 4; do
  "$dem" run "$scene" --out "$tmp/t$t" --threads $t --quiet || { echo "FAILED: run at $t threads"; fail=$((fail + 1)); }
done
check "dumps identical 1 vs 2 threads" cmp -s "$tmp/t1/dump.bin" "$tmp/t2/dump.bin"
check "dumps identical 1 vs 4 threads" cmp -s "$tmp/t1/dump.bin" "$tmp/t4/dump.bin"
check "time series identical 1 vs 2 threads" cmp -s "$tmp/t1/timeseries.csv" "$tmp/t2/timeseries.csv"
"$dem" run "$scene" --out "$tmp/again" --threads 2 --quiet
check "repeated run identical" cmp -s "$tmp/t2/dump.bin" "$tmp/again/dump.bin"
for key in steps particles threads wall_seconds particle_steps_per_second timing \
           contacts_per_particle mean_stress_pa; do
  check "summary has $key" grep -q "\"$key\"" "$tmp/t2/summary.json"
done
check "summary threads" grep -q '"threads": 4' "$tmp/t4/summary.json"

# An existing run folder is refused unless --overwrite.
"$dem" run "$scene" --out "$tmp/t1" --quiet 2>"$tmp/err"; rc=$?
check "existing folder refused (exit $rc)" test $rc -ne 0
check "refusal message" grep -q "not empty" "$tmp/err"
check "overwrite allowed" "$dem" run "$scene" --out "$tmp/t1" --overwrite --quiet

# A bad scene: message names the file, key and line; exit code 2.
"$dem" run "$src/tests/data/bad_scenes/unknown_key.toml" --out "$tmp/bad" 2>"$tmp/err"; rc=$?
check "bad scene exit code 2 (got $rc)" test $rc -eq 2
check "bad scene message" grep -q "unknown_key.toml:5: \[simulation\] key 'stepz': unknown key" "$tmp/err"
"$dem" run "$tmp/none.toml" --out "$tmp/bad2" 2>"$tmp/err"; rc=$?
check "missing scene exit code" test $rc -eq 2
check "missing scene message" grep -q "none.toml: file not found" "$tmp/err"

# An unstable run stops with its own exit code and message, keeping what it wrote.
"$dem" run "$src/tests/data/scenes/unstable_dt.toml" --out "$tmp/unstable" --quiet 2>"$tmp/err"; rc=$?
check "unstable run exit code 3 (got $rc)" test $rc -eq 3
check "unstable run message" grep -q "dem: stopped: step [0-9]* (t = .*dt_rayleigh_fraction" "$tmp/err"
check "unstable run kept its time series" test "$(wc -l < "$tmp/unstable/timeseries.csv")" -gt 1
check "unstable run kept its dump frames" "$dem" info "$tmp/unstable/dump.bin"

# SIGTERM stops a run after the current step with its outputs whole: exit 143, summary
# marked interrupted, the dump readable to its last frame.
cat > "$tmp/long.toml" <<EOF
$(sed 's/^steps = .*/steps = 100000000/' "$scene")
EOF
sed -i "s|^file = \"|file = \"$(dirname "$scene")/|" "$tmp/long.toml"
"$dem" run "$tmp/long.toml" --out "$tmp/long" --quiet & pid=$!
sleep 2; kill -TERM $pid; wait $pid; rc=$?
check "SIGTERM exit code 143 (got $rc)" test $rc -eq 143
check "SIGTERM summary marked" grep -q '"interrupted": "SIGTERM"' "$tmp/long/summary.json"
check "SIGTERM dump readable" "$dem" info "$tmp/long/dump.bin"

# Overlapping spheres at the start: the run stops at step 0 with the pair named, exit 3.
"$dem" run "$src/tests/data/scenes/overlapping.toml" --out "$tmp/overlap" --quiet 2>"$tmp/err"; rc=$?
check "overlapping start exit code 3 (got $rc)" test $rc -eq 3
check "overlapping start message" grep -q "step 0 (t = 0 s): spheres 0 and 1 overlap by 0.8 of the smaller radius" "$tmp/err"

# A sphere fired at 1 km/s, a wall ramming down at 50 m/s: each stops the run, exit 3.
"$dem" run "$src/tests/data/scenes/bullet.toml" --out "$tmp/bullet" --quiet 2>"$tmp/err"; rc=$?
check "1 km/s sphere exit code 3 (got $rc)" test $rc -eq 3
check "1 km/s sphere message names it" grep -q "sphere 16 left the domain" "$tmp/err"
"$dem" run "$src/tests/data/scenes/ram.toml" --out "$tmp/ram" --quiet 2>"$tmp/err"; rc=$?
check "ramming wall exit code 3 (got $rc)" test $rc -eq 3
check "ramming wall message" grep -q "overlap by .* of the smaller radius" "$tmp/err"
check "ramming wall: what was written is kept" test -s "$tmp/ram/checkpoint.bin"

# info and export-vtk on the dump.
check "info" "$dem" info "$tmp/t2/dump.bin"
check "export-vtk" "$dem" export-vtk "$tmp/t2/dump.bin" --out "$tmp/vtk"
check "vtk files" test -s "$tmp/vtk/particles.pvd"
check "--version" "$dem" --version

# dem generate: a small specimen, deterministic; a bad spec names its key; no overwrite.
spec=$src/scenes/triaxial/specimens/test-small.toml
check "generate" "$dem" generate "$spec" --out "$tmp/spec1.xyzr" --threads 1
"$dem" generate "$spec" --out "$tmp/spec2.xyzr" --threads 2 > /dev/null
check "generate deterministic across threads" cmp -s "$tmp/spec1.xyzr" "$tmp/spec2.xyzr"
check "generate header" grep -q "^# void_ratio" "$tmp/spec1.xyzr"
"$dem" generate "$spec" --out "$tmp/spec1.xyzr" 2>"$tmp/err"; rc=$?
check "generate refuses to overwrite (exit $rc)" test $rc -eq 2
printf '[specimen]\nradius = 0.02\nheight = 0.05\nvoid_ratio = 0.6\nradii = [0.0025]\nsectors = 2\n[material]\nshear_modulus = 1e9\npoisson_ratio = 0.3\ndensity = 1000\n' > "$tmp/bad_spec.toml"
"$dem" generate "$tmp/bad_spec.toml" --out "$tmp/x.xyzr" 2>"$tmp/err"; rc=$?
check "bad spec exit code 2 (got $rc)" test $rc -eq 2
check "bad spec message names the key" grep -q "bad_spec.toml:6: \[specimen\] key 'sectors'" "$tmp/err"
printf '[specimen]\nradius = 0.02\nheight = 0.05\nvoid_ratio = 0.6\nradii = [0.0025]\n[material]\nshear_modulus = 1e9\npoisson_ratio = 0.3\ndensity = 1000\n[generation]\nenvelope = "ring"\n' > "$tmp/bad_env.toml"
"$dem" generate "$tmp/bad_env.toml" --out "$tmp/x.xyzr" 2>"$tmp/err"; rc=$?
check "bad envelope exit code 2 (got $rc)" test $rc -eq 2
check "bad envelope message names the key" grep -q "bad_env.toml:11: \[generation\] key 'envelope': expected \"band\" or \"patch\", got \"ring\"" "$tmp/err"
"$dem" analyze macro "$tmp/t1" 2>"$tmp/err"; rc=$?
check "analyze macro without macro.csv (exit $rc)" test $rc -eq 2
check "analyze macro message" grep -q "macro.csv: not found" "$tmp/err"

# dem analyze over a dump: coordination and a region of our own; a bad region is exit 2.
check "analyze coordination" "$dem" analyze coordination "$tmp/t2/dump.bin" --out "$tmp/an" --no-plot --quiet
check "coordination.csv" test -s "$tmp/an/coordination.csv"
check "analyze stress in a box" "$dem" analyze stress "$tmp/t2/dump.bin" --out "$tmp/an2" --no-plot --quiet --region "box:lo=-1,-1,-1;hi=1,1,1"
"$dem" analyze stress "$tmp/t2/dump.bin" --out "$tmp/an3" --region "cylinder:r_out=-1" 2>"$tmp/err"; rc=$?
check "bad region exit code 2 (got $rc)" test $rc -eq 2
check "bad region message names the key" grep -q "r_out" "$tmp/err"
check "analyze strain" "$dem" analyze strain "$tmp/t2/dump.bin" --from first --to last --out "$tmp/st" --no-plot --grid particles
check "strain csv" test -n "$(ls "$tmp"/st/*.csv 2>/dev/null)"
"$dem" analyze strain "$tmp/t2/dump.bin" --from 123456789 --to last --out "$tmp/st2" 2>"$tmp/err"; rc=$?
check "strain missing frame exit 2 (got $rc)" test $rc -eq 2

# The analysis tool on bad dumps: a torn tail is analysed up to it with a warning; another
# format version is refused with its number.
head -c -100 "$tmp/t2/dump.bin" > "$tmp/torn.bin"
"$dem" analyze coordination "$tmp/torn.bin" --out "$tmp/an_torn" --no-plot --quiet 2>"$tmp/err"; rc=$?
check "analyze torn dump exit 0 (got $rc)" test $rc -eq 0
check "analyze torn dump warns" grep -q "is torn" "$tmp/err"
cp "$tmp/t2/dump.bin" "$tmp/v9.bin"
printf '\x09' | dd of="$tmp/v9.bin" bs=1 seek=8 conv=notrunc status=none
"$dem" analyze stress "$tmp/v9.bin" --out "$tmp/an_v9" --no-plot --quiet 2>"$tmp/err"; rc=$?
check "analyze wrong version exit non-zero (got $rc)" test $rc -ne 0
check "analyze wrong version message" grep -q "dump format version 9, this reader reads version 1" "$tmp/err"

finish
