#!/usr/bin/env bash
# The benchmark scripts of bench/ against this build, a few steps each. docs/performance.md
# quotes their tables. Their figures are measured by hand, never here; this test checks that
# each script still runs and prints the rows and columns the docs read. Where a row carries a
# physics figure, it checks that figure too:
# - compare_peers.sh: ours at 1 and 2 threads in the table, with the same contacts per
#   sphere and mean stress (determinism across thread counts);
# - scaling_sizes.sh: a row per thread count, and the memory per particle under 1 KB
#   (the performance issue, target 3);
# - phase_times.sh and ab_paired.sh: the timing breakdown lines and the medians;
# - thread_efficiency.sh: the efficiency summary;
# - host_check: its table (the round trip between the vCPUs, OpenMP's fork and barrier);
# - scorecard.sh: its table of the five targets.
# scorecard.sh runs compare_peers, scaling_sizes and thread_efficiency itself, so their outputs
# are read from its WORK rather than made a second time.
# The peer codes are left out (CONFIGS), so the test needs neither LAMMPS nor LIGGGHTS. It
# does need ../shared/bench beside the checkout.
source "$(dirname "$0")/harness.sh" "$@"
build=$(cd "$(dirname "$dem")/.." && pwd)
bench=$src/bench
steps=20
work=$tmp/score

# The scorecard on a small triaxial run; it keeps each script's output in $work. Two sizes,
# so that scaling_sizes.sh ends on a size after the first, as in a real sitting.
STEPS=$steps REPS=1 CONFIGS="ours_t1 ours_t2" PAIRS=1 SMALL_SIZES="4000 16000" LARGE_SIZES= \
  HOST_ROUND_TRIPS=200 \
  TRIAXIAL=$src/tests/data/scenes/restart_triaxial.toml WORK=$work \
  "$bench/scorecard.sh" "$build" > "$tmp/score.txt" 2>&1

row() {  # row CONFIG: the table row of CONFIG, its cells split by |
  grep "^| $1 | 4000 | $steps | 1 |" "$work/peers.txt"
}
has_row() { row "$1" > /dev/null; }
check "compare_peers: a row for ours at 1 thread" has_row ours_t1
check "compare_peers: a row for ours at 2 threads" has_row ours_t2
same_physics() {  # contacts per sphere and mean stress: the table's 7th and 8th columns
  [ -n "$(row ours_t1 | cut -d'|' -f8,9)" ] &&
    [ "$(row ours_t1 | cut -d'|' -f8,9)" = "$(row ours_t2 | cut -d'|' -f8,9)" ]
}
check "compare_peers: the same contacts and stress at 1 and 2 threads" same_physics

check "scaling_sizes: a row at 1 thread" grep -q "^| 4000 | 1 | $steps |" "$work/sizes.txt"
check "scaling_sizes: a row at 2 threads" grep -q "^| 4000 | 2 | $steps |" "$work/sizes.txt"
check "scaling_sizes: the second size at 2 threads" grep -q "^| 16000 | 2 | $steps |" \
  "$work/sizes.txt"
memory_under_1kb() {  # column 9: bytes per particle in the engine's arrays
  local b
  for b in $(grep -E "^\| [0-9]+ \|" "$work/sizes.txt" | cut -d'|' -f9); do
    [ "$b" -gt 0 ] && [ "$b" -lt 1024 ] || { echo "  $b bytes a particle"; return 1; }
  done
  [ -n "${b:-}" ]
}
check "scaling_sizes: memory per particle under 1 KB" memory_under_1kb

check "thread_efficiency: the summary" grep -Eq "^median of the pairs' efficiencies: [0-9]+%" \
  "$work/efficiency.txt"

check "scorecard: a row for each of the five targets" \
  test "$(grep -c '^| [1-5]\. ' "$tmp/score.txt")" -eq 5
check "scorecard: target 4 from the triaxial run" grep -Eq \
  '^\| 4\. .* \| [0-9.]+ s at 2 threads; membrane \+ wedge [0-9.]+%; macro.csv md5 [0-9a-f]{8} \| (yes|no) \|$' \
  "$tmp/score.txt"
check "scorecard: target 3 from the size table, memory under 1 KB" grep -Eq \
  '^\| 3\. .*4000, 16000 spheres, largest ratio to 4k [0-9.]+; memory [0-9]+–[0-9]+ bytes a particle \| flatness (yes|no), memory yes \|$' \
  "$tmp/score.txt"
check "scorecard: target 2 from the efficiency run" grep -Eq '^\| 2\. .* \| [0-9]+% \(median' \
  "$tmp/score.txt"
# host_check is one of the bench programs, which the sanitizer build leaves out.
if [ -x "$build/bin/host_check" ]; then
  check "host_check: the round trip between the vCPUs" grep -Eq \
    '^\| cache line round trip between cpu 0 and cpu 1 \| [0-9]+ ns \|$' "$work/host.txt"
  check "host_check: the OpenMP figures" grep -Eq \
    '^\| OpenMP barrier, 2 threads \| [0-9.]+ us \|$' "$work/host.txt"
  check "scorecard: target 2 with the host's round trip" grep -Eq \
    "^\| 2\. .*; a cache line's round trip between the vCPUs [0-9]+ ns \| (yes|no) \|$" \
    "$tmp/score.txt"
fi

# size_box.py's files for the peers hold the spheres and the box of the scene it writes for
# ours (else compare_peers.sh would time the peers on other work), and compare_peers.sh runs
# ours on such a box.
/usr/bin/python3 "$bench/size_box.py" 64000 "$tmp/box" "$steps" --peers > /dev/null
same_box() {
  /usr/bin/python3 - "$tmp/box" <<'PY'
import sys, tomllib
d = sys.argv[1]
scene = tomllib.load(open(f"{d}/scene_64000.toml", "rb"))
walls = {w["name"]: w["point"] for w in scene["wall"]}
lx, ly, lz = walls["x_high"][0], walls["y_high"][1], walls["top"][2]
rows = [l.split() for l in open(f"{d}/packing_64000.xyzr")]
lines = open(f"{d}/packing_64000.data").read().split("\n")
n = int(next(l for l in lines if l.endswith(" atoms")).split()[0])
box = [tuple(map(float, l.split()[:2])) for l in lines if l.endswith(("xlo xhi", "ylo yhi", "zlo zhi"))]
atoms = [l.split() for l in lines[lines.index("Atoms") + 2:] if l.strip()]
ok = n == len(rows) == len(atoms) == 64000 and box == [(0.0, lx), (0.0, ly), (0.0, lz)]
ok = ok and abs(lx - 2 * lz) < 1e-15 and abs(ly - lx) < 1e-15
stl = [float(l.split()[3]) for l in open(f"{d}/packing_64000_top.stl") if "vertex" in l]
ok = ok and len(stl) == 6 and all(abs(z - lz) < 1e-12 for z in stl)  # printed to 13 digits
for a, r in zip(atoms, rows):
    same = [abs(float(a[4 + c]) - float(r[c])) <= 1e-15 for c in range(3)]
    ok = ok and all(same) and float(a[2]) == 2 * float(r[3])
sys.exit(0 if ok else 1)
PY
}
check "size_box: the peers' data file and top wall are the scene's spheres and box" same_box
LOGS=$tmp/peers64k STEPS=$steps REPS=1 CONFIGS=ours_t1 SIZES=64000 "$bench/compare_peers.sh" \
  "$build" > "$tmp/peers64k.txt" 2>&1
check "compare_peers: ours on the 64k box" grep -q "^| ours_t1 | 64000 | $steps | 1 |" \
  "$tmp/peers64k.txt"

# phase_times.sh and ab_paired.sh on the size scene scaling_sizes.sh wrote for the scorecard.
WORK=$work/sizes "$bench/phase_times.sh" "$dem" 4000 1 > "$tmp/phase.txt" 2>&1
check "phase_times: the breakdown line" grep -Eq "^4000 dem total [0-9.]+ .*contact [0-9.]+" \
  "$tmp/phase.txt"

# ab_paired.sh names the builds by file name, so it needs two of them.
cp "$dem" "$tmp/dem_a"
cp "$dem" "$tmp/dem_b"
STEPS=$steps ROUNDS=1 WORK=$work/sizes "$bench/ab_paired.sh" 4000 "$tmp/dem_a" "$tmp/dem_b" \
  > "$tmp/ab.txt" 2>&1
check "ab_paired: the medians of both builds" \
  bash -c "grep -Eq '^median dem_a total [0-9.]+' '$tmp/ab.txt' && grep -Eq '^median dem_b total [0-9.]+' '$tmp/ab.txt'"

if [ $fail -gt 0 ]; then
  for f in score.txt score/host.txt score/peers.txt score/sizes.txt score/efficiency.txt \
    peers64k.txt phase.txt ab.txt; do
    echo "--- $f"
    cat "$tmp/$f"
  done
fi
finish
