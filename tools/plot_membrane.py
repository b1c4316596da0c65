#!/usr/bin/python3
"""Draws the membrane unrolled onto S' with its Voronoi cells coloured by the force on each
membrane sphere, like Fig. 3(b) of Cui, O'Sullivan & O'Neill (2007), from the
membrane_cells.csv a run writes at its dump frames.

usage: plot_membrane.py RUN_DIR [--out PNG]"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def main():
    run = sys.argv[1]
    out = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else os.path.join(run, "membrane.png")
    path = os.path.join(run, "membrane_cells.csv")
    with open(path) as f:
        header = f.readline().lstrip("# ").strip()
        rows = list(csv.DictReader(f))
    cells, force, centre = {}, {}, {}
    for r in rows:
        i = int(r["id"])
        cells.setdefault(i, []).append((1e3 * float(r["vertex_s_m"]), 1e3 * float(r["vertex_z_m"])))
        force[i] = float(r["force_N"])
        centre[i] = (1e3 * float(r["s_m"]), 1e3 * float(r["z_m"]))
    ids = sorted(cells)
    meta = dict(part.split(" ", 1) for part in header.split(", "))
    width = 1e3 * float(meta["width"].split()[0])
    zlo, zhi = (1e3 * float(v) for v in meta["z"].split()[0:3:2])
    fig, ax = plt.subplots(figsize=(4.2, 7.0))
    pc = PolyCollection([cells[i] for i in ids], array=[force[i] for i in ids], cmap="viridis",
                        edgecolors="k", linewidths=0.4)
    ax.add_collection(pc)
    ax.plot([centre[i][0] for i in ids], [centre[i][1] for i in ids], "r.", ms=2.5,
            label="membrane sphere centres")
    ax.plot([0, width, width, 0, 0], [zlo, zlo, zhi, zhi, zlo], "k-", lw=1.2)
    ax.set_xlim(-0.05 * width, 1.05 * width)
    ax.set_ylim(zlo - 0.02 * (zhi - zlo), zhi + 0.02 * (zhi - zlo))
    ax.set_aspect("equal")
    ax.set_xlabel("arc length s = R$_c$ $\\phi$ [mm]")
    ax.set_ylabel("z [mm]")
    fig.colorbar(pc, ax=ax, label="membrane force on the sphere [N]", shrink=0.8)
    ax.set_title(f"Unrolled membrane, {len(ids)} spheres\n(step {meta['step']}, p = {float(meta['pressure'].split()[0]) / 1e3:.0f} kPa)",
                 fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), frameon=False, fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(out)


if __name__ == "__main__":
    main()
