#!/usr/bin/python3
"""Maps of local strain like Fig. 17 of Cui, O'Sullivan & O'Neill (2007).

    plot_strain.py DIR/strain.csv --meta DIR/strain_summary.json [--out DIR]
                   [--measure green|small] [--method mls|delaunay|both] [--prefix NAME]

Reads the CSV and summary written by `dem analyze strain` (docs/analysis-strain.md) and draws,
for each method, four panels: |gamma_z-rad|, eps_vol, eps_rad, eps_z for a slab or (rho, z)
view (Fig. 17a, zone 1), |gamma_z-circ|, eps_vol, eps_circ, eps_z for the unrolled exterior
(arc length, z; Fig. 17b, zone 2). Points are averaged over the viewing direction into cells
of the grid spacing; flagged points (too few neighbours, ill-conditioned) are left blank.
Extension and dilation are positive. Writes OUT/strain_mls.png and OUT/strain_delaunay.png.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"plot_strain.py: {path}: empty")
    head, body = rows[0], rows[1:]
    cols = {}
    for k, name in enumerate(head):
        vals = [r[k] for r in body]
        if name.endswith("_status"):
            cols[name] = np.array(vals)
        else:
            cols[name] = np.array([float(v) for v in vals])
    return cols


def view_coords(c, meta):
    view = meta["view"]
    x, y, z = c["x"], c["y"], c["z"]
    if view == "slab":
        t = np.array(meta["view_tangent"])
        u = t[0] * x + t[1] * y + t[2] * z
        return u, z, "along the slab (mm)"
    if view == "unrolled":
        r = meta["view_radius"]
        return r * np.radians(c["phi_deg"]), z, f"arc length at {1e3 * r:.0f} mm (mm)"
    if view == "rz":
        return c["rho"], z, "rho (mm)"
    if view == "yz":
        return y, z, "y (mm)"
    return x, z, "x (mm)"


def bin2d(u, v, val, ok, s):
    """Mean of val over cells of size s in (u, v); NaN where no valid point."""
    u0, v0 = u.min() - 0.5 * s, v.min() - 0.5 * s
    nu = max(1, int(math.ceil((u.max() - u0) / s + 0.5)))
    nv = max(1, int(math.ceil((v.max() - v0) / s + 0.5)))
    iu = np.clip(((u - u0) / s).astype(int), 0, nu - 1)
    iv = np.clip(((v - v0) / s).astype(int), 0, nv - 1)
    total = np.zeros((nv, nu))
    count = np.zeros((nv, nu))
    good = ok & np.isfinite(val)
    np.add.at(total, (iv[good], iu[good]), val[good])
    np.add.at(count, (iv[good], iu[good]), 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return u0 + s * np.arange(nu + 1), v0 + s * np.arange(nv + 1), mean


def panels(meta, measure):
    t = "E" if measure == "green" else "eps"
    vol = ("J_minus_1", r"$\varepsilon_{vol} = \det F - 1$") if measure == "green" else \
        ("eps_vol", r"$\varepsilon_{vol}$")
    if meta["view"] == "unrolled":
        return [(f"{t}_gamma_z_circ", r"$|\gamma_{z\mathrm{-}circ}|$", True), (vol[0], vol[1], False),
                (f"{t}_circ", r"$\varepsilon_{circ}$", False), (f"{t}_z", r"$\varepsilon_z$", False)]
    return [(f"{t}_gamma_z_rad", r"$|\gamma_{z\mathrm{-}rad}|$", True), (vol[0], vol[1], False),
            (f"{t}_rad", r"$\varepsilon_{rad}$", False), (f"{t}_z", r"$\varepsilon_z$", False)]


def plot_method(c, meta, method, measure, out):
    m = "mls" if method == "mls" else "del"
    ok = c[f"{m}_status"] == "ok"
    if not ok.any():
        print(f"plot_strain.py: no valid {method} point, no map", file=sys.stderr)
        return None
    u, v, xlabel = view_coords(c, meta)
    s = meta["grid"]["spacing"] or meta["mean_diameter"]
    # Panels as tall as the data: a 50 x 200 mm slab gets narrow panels, an unrolled quadrant
    # (80 x 200 mm) wider ones.
    span_u, span_v = max(np.ptp(u), s), max(np.ptp(v), s)
    panel_h = 5.0
    panel_w = min(max(panel_h * span_u / span_v, 1.2), 6.0) + 1.6  # + colour bar
    fig, axes = plt.subplots(1, 4, figsize=(4 * panel_w + 0.6, panel_h + 1.4),
                             constrained_layout=True)
    for ax, (col, label, magnitude) in zip(axes, panels(meta, measure)):
        val = c[f"{m}_{col}"]
        if magnitude:
            val = np.abs(val)
        ue, ve, grid = bin2d(u, v, val, ok, s)
        finite = grid[np.isfinite(grid)]
        if magnitude:
            vmax = np.percentile(finite, 99) if finite.size else 1.0
            kw = dict(cmap="viridis", vmin=0.0, vmax=max(vmax, 1e-12))
        else:
            lim = np.percentile(np.abs(finite), 99) if finite.size else 1.0
            kw = dict(cmap="RdBu_r", vmin=-max(lim, 1e-12), vmax=max(lim, 1e-12))
        pc = ax.pcolormesh(1e3 * ue, 1e3 * ve, grid, shading="flat", **kw)
        ax.set_aspect("equal")
        ax.set_title(label)
        ax.set_xlabel(xlabel)
        fig.colorbar(pc, ax=ax, shrink=0.75, aspect=25, pad=0.04)
    axes[0].set_ylabel("z (mm)")
    name = meta.get("region_name") or meta["region"]
    mname = "moving least squares" if method == "mls" else "Delaunay tessellation"
    kind = "Green-Lagrange" if measure == "green" else "small strain"
    scale = (f"support {1e3 * meta['support']:.1f} mm" if method == "mls" else
             f"averaging radius {1e3 * meta['cell']:.1f} mm")
    fig.suptitle(f"{mname} ({kind}), steps {meta['from']['step']} -> {meta['to']['step']}, "
                 f"region {name}; {int(ok.sum())}/{ok.size} points ({scale})", fontsize=10)
    path = os.path.join(out, f"strain_{method}.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("--meta", required=True)
    ap.add_argument("--out")
    ap.add_argument("--measure", choices=["green", "small"])
    ap.add_argument("--method", choices=["mls", "delaunay", "both"], default="both")
    a = ap.parse_args()
    with open(a.meta) as f:
        meta = json.load(f)
    c = read_csv(a.csv)
    if c["x"].size == 0:
        sys.exit("plot_strain.py: no points")
    out = a.out or os.path.dirname(os.path.abspath(a.csv))
    measure = a.measure or meta.get("measure", "green")
    methods = ["mls", "delaunay"] if a.method == "both" else [a.method]
    for method in methods:
        if method == "delaunay" and meta.get("region_average", {}).get("delaunay") is None:
            continue
        p = plot_method(c, meta, method, measure, out)
        if p:
            print(f"wrote {p}")


if __name__ == "__main__":
    main()
