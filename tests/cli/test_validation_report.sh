#!/usr/bin/env bash
# The triaxial validation report (tools/validation/triaxial_report.py, the last step of the
# `validation` target) on one small triaxial run, filed under the default scene's name. The
# report reads summary.json, macro.csv and dump.bin of the 45-minute runs; this test checks, in
# seconds, that it still reads what the run writes:
# - only the part between the markers of the doc is rewritten;
# - the run's peak angles appear in the table as summary.json has them, and a scene not run
#   is marked so;
# - the Fig. 4 plot is written;
# - tools/validation/e0_sweep.py reads the run too (its table row and plot), and refuses a
#   folder that holds no run.
source "$(dirname "$0")/harness.sh" "$@"
runs=$tmp/runs
"$dem" run "$src/tests/data/scenes/restart_triaxial.toml" --out "$runs/mono-periodic" --quiet \
  --threads 1
printf 'before\n<!-- triaxial:begin -->\nold table\n<!-- triaxial:end -->\nafter\n' > "$tmp/doc.md"
/usr/bin/python3 "$src/tools/validation/triaxial_report.py" "$runs" --doc "$tmp/doc.md" \
  --figures "$tmp/figures" > "$tmp/report.txt" 2>&1
check "report: exit status 0" test $? -eq 0

check "doc: text before the markers kept" grep -qx before "$tmp/doc.md"
check "doc: text after the markers kept" grep -qx after "$tmp/doc.md"
check "doc: the old table replaced" bash -c "! grep -q 'old table' '$tmp/doc.md'"
peak() {  # peak KEY: summary.json's value of KEY to two decimals
  /usr/bin/python3 -c "import json,sys; print(f\"{json.load(open(sys.argv[1]))[sys.argv[2]]:.2f}\")" \
    "$runs/mono-periodic/summary.json" "$1"
}
row_has() {  # row_has QUANTITY KEY: the table row of mono-periodic for QUANTITY shows KEY's value
  grep "^| mono-periodic | $1 " "$tmp/doc.md" | grep -q "| $(peak "$2")° |"
}
check "table: the uncorrected peak as in summary.json" row_has "no area correction" phi_peak_deg
check "table: the corrected peak as in summary.json" row_has "area corrected" \
  phi_peak_area_corrected_deg
check "table: a scene not run is marked" grep -q "^| poly-periodic | no area correction | .* | not run |" \
  "$tmp/doc.md"
check "figure: Fig. 4 of the run" test -s "$tmp/figures/triaxial_fig4a_mono.png"

# tools/validation/e0_sweep.py (the peaks against e0, run_e0_sweep.sh's table) on the same run.
/usr/bin/python3 "$src/tools/validation/e0_sweep.py" "$runs/mono-periodic" \
  --figure "$tmp/figures/e0.png" > "$tmp/e0.txt" 2>&1
e0_row() {  # the run's row shows summary.json's e0 and both peaks
  local e0
  e0=$(/usr/bin/python3 -c "import json,sys; print(f\"{json.load(open(sys.argv[1]))['initial_void_ratio']:.4f}\")" \
    "$runs/mono-periodic/summary.json")
  grep "^| mono-periodic | $e0" "$tmp/e0.txt" | grep -q "| $(peak phi_peak_deg)° at " &&
    grep "^| mono-periodic | $e0" "$tmp/e0.txt" | grep -q "| $(peak phi_peak_area_corrected_deg)° at "
}
check "e0 sweep: the run's e0 and peaks in the table" e0_row
check "e0 sweep: the plot" test -s "$tmp/figures/e0.png"
mkdir -p "$tmp/not-a-run"
/usr/bin/python3 "$src/tools/validation/e0_sweep.py" "$tmp/not-a-run" > "$tmp/e0-bad.txt" 2>&1
check "e0 sweep: a folder without a run is refused" test $? -ne 0
check "e0 sweep: the message names the missing file" grep -q "not-a-run/summary.json: missing" \
  "$tmp/e0-bad.txt"
# The trend line: peaks 16.5, 15.5 and 14.5 at e0 0.60, 0.61 and 0.62 lie on -1° per 0.01,
# which reaches the mono band's lower edge, 15.6°, at e0 0.609; 10° lower, only at 0.509.
trend_line() {
  PYTHONPATH=$src/tools/validation /usr/bin/python3 - <<'PY'
import e0_sweep as s
runs = [{"initial_void_ratio": e, "phi_peak_area_corrected_deg": c}
        for e, c in ((0.60, 16.5), (0.61, 15.5), (0.62, 14.5))]
paper = s.paper_targets("mono")
slope, e_in = s.trend(runs, paper)
lo = paper["corrected"][0]
ok = abs(slope + 100.0) < 1e-9 and abs(e_in - 0.609) < 1e-9
ok = ok and abs(lo - 15.6) < 1e-12 and s.trend(runs[:2], paper) is None
# A line that reaches the band only far from the runs (here at e0 0.509): no crossing.
far = [dict(r, phi_peak_area_corrected_deg=r["phi_peak_area_corrected_deg"] - 10.0) for r in runs]
ok = ok and s.trend(far, paper)[1] is None
raise SystemExit(0 if ok else 1)
PY
}
check "e0 sweep: the least-squares line and where it enters the band" trend_line

[ $fail -gt 0 ] && cat "$tmp/report.txt" "$tmp/e0.txt"
finish
