#!/usr/bin/python3
"""The peaks of triaxial runs against their initial void ratio (issue 5; docs/validation.md,
"The peaks against the initial void ratio"): a markdown table of each run's e0, N0, peak
angles with and without area correction, platen imbalance (summary.json's, the issue's check)
and Table 1's e and N at 3.1% and 12.2% axial strain (interpolated, as the report does); the
least-squares line of the corrected peak against e0; and a plot of the peaks against e0 with
the paper's bands and each angle's line.
    /usr/bin/python3 tools/validation/e0_sweep.py RUN_DIR... [--figure PNG]
Each RUN_DIR is a `dem run` output folder of a triaxial scene (summary.json, macro.csv).
tools/validation/run_e0_sweep.sh makes the runs and calls this.
"""
import argparse
import os
import sys

import numpy as np

# The report's pieces, so that a run reads, and a target is judged, as in its table:
# load (summary.json and macro.csv), TARGETS (the paper's peaks and tolerances), band and
# at_strain (Table 1's strains, interpolated).
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import triaxial_report as report  # noqa: E402

# The e0 targets of issue 5 (the report's TARGETS have the peaks only).
E0 = {"mono": (0.615, 0.005), "poly": (0.604, 0.005)}


def paper_targets(specimen):
    """The e0, the peak bands (lo, hi) and their labels for 'mono' or 'poly'."""
    t = {"e0": E0[specimen]}
    for scene, key, values, tol, _ in report.TARGETS:
        if scene == f"{specimen}-periodic":
            name = "peak" if key == "phi_peak_deg" else "corrected"
            t[name] = (min(values) - tol, max(values) + tol)
            t[name + "_values"], t[name + "_tol"] = values, tol
    return t


def load(run):
    """The figures of one run folder, or exit naming the file that is missing or broken."""
    for f in ("summary.json", "macro.csv"):
        if not os.path.exists(os.path.join(run, f)):
            sys.exit(f"e0_sweep: {os.path.join(run, f)}: missing "
                     f"(is {run} a triaxial run's output folder?)")
    run = os.path.normpath(run)
    try:
        s = report.load(os.path.dirname(run), os.path.basename(run))
        keys = ("initial_void_ratio", "initial_coordination", "phi_peak_deg",
                "phi_peak_axial_strain", "phi_peak_area_corrected_deg",
                "phi_peak_area_corrected_axial_strain", "platen_force_imbalance_max")
        r = {k: float(s[k]) for k in keys}
        if not s["macro"]:
            sys.exit(f"e0_sweep: {os.path.join(run, 'macro.csv')}: no rows")
        r["t1"] = {eps: (report.at_strain(s, eps, "void_ratio"),
                         report.at_strain(s, eps, "coordination")) for eps in (3.1, 12.2)}
    except (KeyError, ValueError) as err:
        sys.exit(f"e0_sweep: {run}: cannot read {err}")
    r["name"] = os.path.basename(run)
    return r


def table(runs, paper):
    lines = ["| run | e0 | N0 | phi'peak, no correction | area corrected | platen imbalance "
             "| e / N at 3.1% | e / N at 12.2% |",
             "|---|---|---|---|---|---|---|---|"]
    for r in sorted(runs, key=lambda r: -r["initial_void_ratio"]):
        e0, tol = paper["e0"]
        e0_ok = abs(r["initial_void_ratio"] - e0) <= tol
        p_ok = report.band(r["phi_peak_deg"], paper["peak_values"], paper["peak_tol"])[1]
        c_ok = report.band(r["phi_peak_area_corrected_deg"], paper["corrected_values"],
                           paper["corrected_tol"])[1]
        mark = lambda ok: "" if ok else " (out)"
        cells = [
            r["name"],
            f"{r['initial_void_ratio']:.4f}{mark(e0_ok)}",
            f"{r['initial_coordination']:.2f}",
            f"{r['phi_peak_deg']:.2f}° at {100 * r['phi_peak_axial_strain']:.1f}%{mark(p_ok)}",
            f"{r['phi_peak_area_corrected_deg']:.2f}° at "
            f"{100 * r['phi_peak_area_corrected_axial_strain']:.1f}%{mark(c_ok)}",
            f"{100 * r['platen_force_imbalance_max']:.1f}%",
        ] + [f"{r['t1'][eps][0]:.3f} / {r['t1'][eps][1]:.2f}" for eps in (3.1, 12.2)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


REACH = 0.01  # trend(): how far beyond the runs' e0 the line's crossing is reported


def fit(runs, key):
    """The least-squares line (slope in degrees per unit of e0, intercept) of the angle `key`
    against e0 over every run; None with fewer than three distinct e0."""
    e0 = [r["initial_void_ratio"] for r in runs]
    if len(set(e0)) < 3:
        return None
    return tuple(np.polyfit(e0, [r[key] for r in runs], 1))


def trend(runs, paper):
    """The corrected peak's line (fit) as its slope, and the e0 at which it reaches the lower
    edge of the paper's corrected band, or None when that is more than REACH from the runs'
    e0 (a line that crosses only far away says nothing). None with fewer than three e0."""
    line = fit(runs, "phi_peak_area_corrected_deg")
    if line is None:
        return None
    slope, icpt = line
    e0 = [r["initial_void_ratio"] for r in runs]
    cross = (paper["corrected"][0] - icpt) / slope if slope != 0 else None
    if cross is not None and not min(e0) - REACH <= cross <= max(e0) + REACH:
        cross = None
    return slope, cross


def plot(runs, path, paper, title):
    plt = report.plt
    runs = sorted(runs, key=lambda r: r["initial_void_ratio"])
    e0 = [r["initial_void_ratio"] for r in runs]
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=150)
    e0c, tol = paper["e0"]
    deg = lambda v: "–".join(f"{x:.1f}" for x in v) + "°"
    ax.axhspan(*paper["peak"], color="tab:blue", alpha=0.12,
               label=f"paper, no correction: {deg(paper['peak_values'])} ± {paper['peak_tol']}°")
    ax.axhspan(*paper["corrected"], color="tab:orange", alpha=0.15,
               label=f"paper, area corrected: {deg(paper['corrected_values'])} widened by "
                     f"{paper['corrected_tol']}°")
    ax.axvspan(e0c - tol, e0c + tol, facecolor="none", edgecolor="0.8", hatch="//",
               linewidth=0.0, zorder=0, label=f"paper e0: {e0c} ± {tol}")
    # Each run a point (a run NAME-sS is another specimen of NAME's target, from seed S); with
    # three or more distinct e0, each angle's least-squares line over every run.
    for key, style, line, colour, label in (
            ("phi_peak_deg", "o", "-", "tab:blue", "ours, no area correction"),
            ("phi_peak_area_corrected_deg", "s", "--", "tab:orange", "ours, area corrected")):
        ax.plot(e0, [r[key] for r in runs], style, color=colour, alpha=0.7, label=label)
        line_fit = fit(runs, key)
        if line_fit:
            slope, icpt = line_fit
            xs = np.array([min(e0), max(e0)])
            ax.plot(xs, slope * xs + icpt, line, color=colour, linewidth=1.2,
                    label=f"least squares: {slope / 100:+.2f}° per 0.01 of e0")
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
    ap.add_argument("--paper", choices=sorted(E0), default="mono",
                    help="the paper's specimen whose targets to mark (default mono)")
    ap.add_argument("--title", default="Monodisperse periodic quadrant: peaks against e0")
    a = ap.parse_args()
    runs = [load(d) for d in a.runs]
    paper = paper_targets(a.paper)
    print(table(runs, paper))
    t = trend(runs, paper)
    if t:
        lo = paper["corrected"][0]
        where = (f"it reaches the paper's band ({lo:.1f}°) at e0 = {t[1]:.4f}"
                 if t[1] is not None else
                 f"it does not reach the paper's band ({lo:.1f}°) within {REACH} of their e0")
        print(f"\ncorrected peak against e0, least squares over the {len(runs)} runs: "
              f"{t[0] / 100:+.2f}° per 0.01 of e0; {where}")
    if a.figure:
        plot(runs, a.figure, paper, a.title)
        print(f"\nfigure: {a.figure}")


if __name__ == "__main__":
    main()
