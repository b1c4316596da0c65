#!/usr/bin/python3
"""The peaks of triaxial runs against their initial void ratio (issue 5; docs/validation.md,
"The peaks against the initial void ratio"): a markdown table of each run's e0, N0, peak
angles with and without area correction, platen imbalance and Table 1's e and N at 3.1% and
12.2% axial strain, and a plot of the peaks against e0 with the paper's bands.
    /usr/bin/python3 tools/validation/e0_sweep.py RUN_DIR... [--figure PNG]
Each RUN_DIR is a `dem run` output folder of a triaxial scene (summary.json, macro.csv).
tools/validation/run_e0_sweep.sh makes the runs and calls this.
"""
import argparse
import csv
import json
import os
import sys

# The paper's targets (issue 5; SPEC.md section 5), per specimen: e0 and its tolerance; the
# band of phi'peak without area correction (the paper's value(s) +- 1.0 degree) and with it
# (the paper's two values widened by 0.5 degree).
PAPER = {
    "mono": {"e0": (0.615, 0.005), "peak": (19.2 - 1.0, 19.2 + 1.0),
             "corrected": (16.1 - 0.5, 17.4 + 0.5), "label": "19.2°", "clabel": "16.1–17.4°"},
    "poly": {"e0": (0.604, 0.005), "peak": (20.0 - 1.0, 20.1 + 1.0),
             "corrected": (15.9 - 0.5, 16.2 + 0.5), "label": "20.0–20.1°", "clabel": "15.9–16.2°"},
}


def load(run):
    """The figures of one run folder, or exit naming the file that is missing or broken."""
    paths = {k: os.path.join(run, k) for k in ("summary.json", "macro.csv")}
    for p in paths.values():
        if not os.path.exists(p):
            sys.exit(f"e0_sweep: {p}: missing (is {run} a triaxial run's output folder?)")
    try:
        s = json.load(open(paths["summary.json"]))
        rows = list(csv.DictReader(open(paths["macro.csv"])))
        keys = ("initial_void_ratio", "initial_coordination", "phi_peak_deg",
                "phi_peak_axial_strain", "phi_peak_area_corrected_deg",
                "phi_peak_area_corrected_axial_strain")
        r = {k: float(s[k]) for k in keys}
        strain = [float(x["axial_strain"]) for x in rows]
        top = [float(x["top_force_N"]) for x in rows]
        bottom = [float(x["bottom_force_N"]) for x in rows]
        e = [float(x["void_ratio"]) for x in rows]
        n = [float(x["coordination"]) for x in rows]
    except (KeyError, ValueError, json.JSONDecodeError) as err:
        sys.exit(f"e0_sweep: {run}: cannot read {err}")
    if not rows:
        sys.exit(f"e0_sweep: {paths['macro.csv']}: no rows")
    # Platen imbalance beyond 0.5% strain, as the report's quasi-static check.
    late = [abs(t - b) / (0.5 * (t + b)) for a, t, b in zip(strain, top, bottom)
            if a > 0.005 and t + b > 0]
    r["imbalance"] = max(late) if late else float("nan")

    def at(eps):  # e and N of the row nearest an axial strain
        k = min(range(len(strain)), key=lambda i: abs(strain[i] - eps))
        return e[k], n[k]

    r["t1"] = {eps: at(eps) for eps in (0.031, 0.122)}
    r["name"] = os.path.basename(os.path.normpath(run))
    return r


def table(runs, paper):
    lines = ["| run | e0 | N0 | phi'peak, no correction | area corrected | platen imbalance "
             "| e / N at 3.1% | e / N at 12.2% |",
             "|---|---|---|---|---|---|---|---|"]
    for r in sorted(runs, key=lambda r: -r["initial_void_ratio"]):
        e0, tol = paper["e0"]
        e0_ok = abs(r["initial_void_ratio"] - e0) <= tol
        p_ok = paper["peak"][0] <= r["phi_peak_deg"] <= paper["peak"][1]
        c_ok = paper["corrected"][0] <= r["phi_peak_area_corrected_deg"] <= paper["corrected"][1]
        mark = lambda ok: "" if ok else " (out)"
        cells = [
            r["name"],
            f"{r['initial_void_ratio']:.4f}{mark(e0_ok)}",
            f"{r['initial_coordination']:.2f}",
            f"{r['phi_peak_deg']:.2f}° at {100 * r['phi_peak_axial_strain']:.1f}%{mark(p_ok)}",
            f"{r['phi_peak_area_corrected_deg']:.2f}° at "
            f"{100 * r['phi_peak_area_corrected_axial_strain']:.1f}%{mark(c_ok)}",
            f"{100 * r['imbalance']:.1f}%",
        ] + [f"{r['t1'][eps][0]:.3f} / {r['t1'][eps][1]:.2f}" for eps in (0.031, 0.122)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(runs, path, paper, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = sorted(runs, key=lambda r: r["initial_void_ratio"])
    e0 = [r["initial_void_ratio"] for r in runs]
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=150)
    e0c, tol = paper["e0"]
    ax.axhspan(*paper["peak"], color="tab:blue", alpha=0.12,
               label=f"paper, no correction: {paper['label']} ± 1.0°")
    ax.axhspan(*paper["corrected"], color="tab:orange", alpha=0.15,
               label=f"paper, area corrected: {paper['clabel']} widened by 0.5°")
    ax.axvspan(e0c - tol, e0c + tol, facecolor="none", edgecolor="0.8", hatch="//",
               linewidth=0.0, zorder=0, label=f"paper e0: {e0c} ± {tol}")
    ax.plot(e0, [r["phi_peak_deg"] for r in runs], "o-", color="tab:blue",
            label="ours, no area correction")
    ax.plot(e0, [r["phi_peak_area_corrected_deg"] for r in runs], "s--", color="tab:orange",
            label="ours, area corrected")
    ax.set_xlabel("initial void ratio e0 (start of shearing, 80 kPa)")
    ax.set_ylabel("peak angle of shearing resistance φ'peak (°)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="dem run output folders of triaxial scenes")
    ap.add_argument("--figure", help="write the plot of the peaks against e0 here (PNG)")
    ap.add_argument("--paper", choices=sorted(PAPER), default="mono",
                    help="the paper's specimen whose targets to mark (default mono)")
    ap.add_argument("--title", default="Monodisperse periodic quadrant: peaks against e0")
    a = ap.parse_args()
    runs = [load(d) for d in a.runs]
    print(table(runs, PAPER[a.paper]))
    if a.figure:
        plot(runs, a.figure, PAPER[a.paper], a.title)
        print(f"\nfigure: {a.figure}")


if __name__ == "__main__":
    main()
