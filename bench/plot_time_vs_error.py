#!/usr/bin/env python3
"""Pareto plot of run time against error from bench/time_vs_error (issue 8 §1).

    plot_time_vs_error.py TIME_VS_ERROR.csv OUT.png

One panel per case (impact, elastic, triaxial; the triaxial case twice, for its two
errors), log-log: run time of the step loop on one thread on x, the case's error on y, one marker per knob with its value written beside the
point, the Pareto front (the settings that no other setting beats in both time and error) as
a step line, and the shipped default circled. Rows whose error is exactly zero (the triaxial
reference itself) cannot be drawn on a log axis and are shown as a vertical line at their
run time. For the triaxial case the scatter of the specimen itself (the runs from slightly
perturbed starts against the unperturbed run at the shipped time step) is drawn as a
horizontal band.
"""
import csv
import math
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogFormatterSciNotation  # noqa: E402

# Secondary series drawn as open markers (no Pareto front): case -> (regex on the note, label)
SECONDARY = {
    "impact": (r"vs dt 0\.05: spin ([0-9.eE+-]+)",
               "(a) open: spin against the dt 0.05 run\n(discretisation only); filled: against\nthe gross-sliding limit"),
}
# (case, CSV column, title, y label, regex of the specimen scatter in the note or None)
PANELS = [
    ("impact", "error", "(a) Chung & Ooi (2011) oblique impact (test 4)",
     "largest relative error of the rebound spin\nover incidences 40–85° (–)", None),
    ("elastic", "error", "(b) elastic frictionless dense packing (338 spheres)",
     r"energy drift $|E_\mathrm{end}-E_0|/E_0$ per $10^6$ steps (–)", None),
    ("triaxial", "error", "(c) small triaxial test (145 spheres): peak",
     r"$|\varphi'_\mathrm{peak}-\varphi'_\mathrm{peak,ref}|$ (degrees)",
     r"scatter of the specimen.*vs the dt [0-9.]+ run ([0-9.eE+-]+) deg"),
    ("triaxial", "error2", "(d) small triaxial test: stress-ratio curve",
     "RMS difference of $(\\sigma_1-\\sigma_3)/(\\sigma_1+\\sigma_3)$\n"
     "from the reference curve (–)",
     r"scatter of the specimen.*curve rms ([0-9.eE+-]+)"),
]
KNOBS = {
    "dt_rayleigh_fraction": ("time step / Rayleigh step", "o", "tab:blue"),
    "skin_over_radius": ("skin / radius", "s", "tab:orange"),
    "reorder_every": ("reorder every N rebuilds", "D", "tab:green"),
    "membrane_stress_tolerance": ("membrane stress tolerance", "^", "tab:purple"),
    "membrane_displacement_limit_over_rmin": ("membrane displacement limit / r_min", "v",
                                              "tab:brown"),
    "density_scale": ("density scale", "P", "tab:red"),
    "perturbed_start_seed": ("perturbed start (seed)", "X", "tab:gray"),
}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("value", "run_seconds", "error", "error2"):
            r[k] = float(r[k]) if r[k] != "" else math.nan
    return rows


def label_value(knob, v):
    if knob == "perturbed_start_seed":
        return f"#{v:g}"
    return f"{v:g}"


_SCI = LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(10, 10))


def minor_label(x, pos):
    """Labels the minor ticks at 2 and 5 times a power of ten (axes spanning few decades)."""
    if x <= 0:
        return ""
    m = x / 10 ** math.floor(math.log10(x) + 1e-9)
    return _SCI(x, pos) if min(abs(m - 2), abs(m - 5)) < 1e-6 else ""


def pareto(points):
    """Points (t, e) not beaten in both time and error by another, sorted by time."""
    front, best = [], math.inf
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def panel(ax, rows, col, title, ylabel, scatter_re):
    rows = [dict(r, err=r[col]) for r in rows if not math.isnan(r[col])]
    pts = [(r["run_seconds"], r["err"]) for r in rows if r["err"] > 0]
    for knob, (name, marker, colour) in KNOBS.items():
        sel = [r for r in rows if r["knob"] == knob and r["err"] > 0]
        if not sel:
            continue
        ax.scatter([r["run_seconds"] for r in sel], [r["err"] for r in sel], marker=marker,
                   s=46, color=colour, edgecolor="black", linewidth=0.5, label=name, zorder=3)
        for r in sel:
            ax.annotate(label_value(knob, r["value"]), (r["run_seconds"], r["err"]),
                        xytext=(4, 3), textcoords="offset points", fontsize=7, color=colour)
    if col == "error" and rows and rows[0]["case"] in SECONDARY:
        regex, name = SECONDARY[rows[0]["case"]]
        sec = [(r["run_seconds"], float(m.group(1)), r["value"])
               for r, m in ((r, re.search(regex, r["note"])) for r in rows) if m]
        sec = [p for p in sec if p[1] > 0]
        if sec:
            ax.scatter([p[0] for p in sec], [p[1] for p in sec], marker="o", s=46,
                       facecolor="none", edgecolor="tab:blue", linewidth=1.0, label=name,
                       zorder=3)
            for t, e, v in sec:
                ax.annotate(f"{v:g}", (t, e), xytext=(4, -9), textcoords="offset points",
                            fontsize=7, color="tab:blue")
    front = pareto(pts)
    if front:
        t, e = zip(*front)
        tmax = max(p[0] for p in pts) * 1.3
        ax.step(list(t) + [tmax], list(e) + [e[-1]], where="post", color="black", lw=1.2,
                label="Pareto front", zorder=2)
    shipped = [r for r in rows if "shipped default" in r["note"] and r["err"] > 0]
    if shipped:
        ax.scatter([r["run_seconds"] for r in shipped], [r["err"] for r in shipped], s=260,
                   facecolor="none", edgecolor="red", linewidth=1.6, label="shipped default",
                   zorder=4)
    for r in rows:
        if r["err"] == 0:
            ax.axvline(r["run_seconds"], color="tab:blue", ls=":", lw=1.2,
                       label=f"reference (dt {r['value']:g}; error 0)")
    if scatter_re:
        sc = [float(m.group(1)) for m in (re.search(scatter_re, r["note"]) for r in rows) if m]
        sc = [v for v in sc if v > 0]
        if sc:
            ax.axhspan(min(sc), max(sc), color="0.85", zorder=0,
                       label="perturbed starts against the\nunperturbed dt 0.3 run (range)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_minor_formatter(FuncFormatter(minor_label))
    ax.set_xlabel("run time of the step loop, 1 thread (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="major", color="0.8", lw=0.6)
    ax.grid(True, which="minor", color="0.92", lw=0.4)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_time_vs_error.py TIME_VS_ERROR.csv OUT.png")
    rows = read(sys.argv[1])
    panels = [p for p in PANELS if any(r["case"] == p[0] for r in rows)]
    ncol = 2 if len(panels) > 1 else 1
    nrow = (len(panels) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 5.0 * nrow), squeeze=False)
    for ax, (case, col, title, ylabel, sc) in zip(axes.flat, panels):
        panel(ax, [r for r in rows if r["case"] == case], col, title, ylabel, sc)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    # One legend for all panels (the knobs keep their marker everywhere).
    handles = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=4, fontsize=8,
               frameon=False)
    fig.suptitle("Run time against error of the accuracy knobs (bench/time_vs_error.sh)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.03 + 0.04 * math.ceil(len(handles) / 4) / nrow, 1, 1))
    fig.savefig(sys.argv[2], dpi=150)


if __name__ == "__main__":
    main()
