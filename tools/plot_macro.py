#!/usr/bin/python3
"""Stress-strain plot of a triaxial run like Fig. 4 of Cui, O'Sullivan & O'Neill (2007).

    plot_macro.py RUN_DIR [RUN_DIR ...] [--out FILE] [--paper mono|poly|none] [--label L ...]

Reads RUN_DIR/macro.csv (docs/triaxial.md) and draws, against axial strain, the stress ratio
(s1 - s3)/(s1 + s3) without and with the area correction, and the volumetric strain
(dilation positive). The paper's peak values (SPEC.md §5) are marked as dashed lines.
Writes RUN_DIR/stress_strain.png unless --out is given.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PAPER = {  # sin(phi'_peak) of the paper's DEM runs and lab tests, degrees
    "mono": {"DEM, no area correction": [19.2], "DEM, area corrected": [17.4, 16.1],
             "laboratory": [17.9, 18.7]},
    "poly": {"DEM, no area correction": [20.0, 20.1], "DEM, area corrected": [15.9, 16.2],
             "laboratory": [18.5, 18.8]},
}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out")
    ap.add_argument("--paper", default="mono", choices=["mono", "poly", "none"])
    ap.add_argument("--label", action="append")
    a = ap.parse_args()
    fig, (ax, axv) = plt.subplots(2, 1, figsize=(6.4, 7.2), sharex=True,
                                  gridspec_kw={"height_ratios": [2, 1]})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, run in enumerate(a.runs):
        path = os.path.join(run, "macro.csv")
        if not os.path.exists(path):
            sys.exit(f"{path}: not found (is {run} the output folder of a triaxial run?)")
        m = read(path)
        eps = [100 * e for e in m["axial_strain"]]
        c = colours[k % len(colours)]
        name = a.label[k] if a.label and k < len(a.label) else os.path.basename(run.rstrip("/"))
        p1 = max(m["stress_ratio"])
        p2 = max(m["stress_ratio_area_corrected"])
        ax.plot(eps, m["stress_ratio"], color=c, lw=1.2,
                label=f"{name}: original area (peak {math.degrees(math.asin(p1)):.1f}°)")
        ax.plot(eps, m["stress_ratio_area_corrected"], color=c, lw=1.2, ls="--",
                label=f"{name}: area corrected (peak {math.degrees(math.asin(p2)):.1f}°)")
        axv.plot(eps, [100 * v for v in m["volumetric_strain"]], color=c, lw=1.2, label=name)
    if a.paper != "none":
        styles = {"DEM, no area correction": ("k", "-."), "DEM, area corrected": ("grey", ":"),
                  "laboratory": ("tab:red", ":")}
        for what, degs in PAPER[a.paper].items():
            col, ls = styles[what]
            for j, d in enumerate(degs):
                ax.axhline(math.sin(math.radians(d)), color=col, ls=ls, lw=0.9,
                           label=f"paper {what}: {', '.join(f'{x}°' for x in degs)}"
                           if j == 0 else None)
    ax.set_ylabel(r"stress ratio $(\sigma_1-\sigma_3)/(\sigma_1+\sigma_3)$")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Triaxial compression, Cui, O'Sullivan & O'Neill (2007) Fig. 4", fontsize=10)
    axv.set_xlabel("axial strain (%)")
    axv.set_ylabel("volumetric strain (%)\n(dilation positive)")
    axv.axhline(0, color="k", lw=0.5)
    axv.grid(alpha=0.3)
    axv.set_xlim(left=0)
    fig.tight_layout()
    out = a.out or os.path.join(a.runs[0], "stress_strain.png")
    fig.savefig(out, dpi=150)
    print(out)


if __name__ == "__main__":
    main()
