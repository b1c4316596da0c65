#!/usr/bin/env python3
"""Figures of the micro-scale analyses (docs/analysis.md), drawn from the CSV files that
`dem analyze stress|fabric|coordination|forces|rotations|shape` write.

    plot_micro.py stress CSV --out PNG [--macro macro.csv]     Fig. 9b
    plot_micro.py fabric CSV --out PNG                          Fig. 15a,b
    plot_micro.py coordination CSV --out PNG                    Fig. 15c,d and Table 1
    plot_micro.py forces CSV --out NETWORK.png --rose ROSE.png  Figs 11 and 12
    plot_micro.py rotations CSV --out PNG                       Fig. 18
    plot_micro.py shape CSV --out PNG                           Figs 6 and 8

Needs numpy and matplotlib (/usr/bin/python3 has both). Reads the CSV with the csv module
(empty fields are NaN).
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402


FROM_STEP = None  # --from-step: leave out frames before it (before shearing)


def read_csv(path, frames=True):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if frames and FROM_STEP is not None and rows and "step" in rows[0]:
        rows = [r for r in rows if int(r["step"]) >= FROM_STEP]
    if not rows:
        return {}, rows
    cols = {}
    for k in rows[0].keys():
        vals = []
        numeric = True
        for r in rows:
            v = r[k]
            if v == "":
                vals.append(math.nan)
                continue
            try:
                vals.append(float(v))
            except ValueError:
                numeric = False
                break
        cols[k] = np.array(vals) if numeric else np.array([r[k] for r in rows])
    return cols, rows


def x_axis(cols):
    """Axial strain in % if the frames have one, else the step."""
    eps = cols["axial_strain"]
    if np.all(np.isfinite(eps)) and np.ptp(eps) > 0:
        return 100 * eps, "axial strain $\\epsilon_a$ (%)"
    return cols["step"], "step"


def load(a):
    """The rows of a.csv as columns, and their x axis; exits on a file without rows."""
    cols, _ = read_csv(a.csv)
    if not cols:
        sys.exit(f"{a.csv}: no rows")
    x, xlabel = x_axis(cols)
    return cols, x, xlabel


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=150)


def ordered(names):
    seen = []
    for n in names:
        if n not in seen:
            seen.append(n)
    return seen


def plot_stress(a):
    cols, x, xlabel = load(a)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.5, 7.5), sharex=True,
                                   gridspec_kw={"height_ratios": [3, 2]})
    for name in ordered(cols["region"]):
        m = cols["region"] == name
        order = np.argsort(x[m])
        ax1.plot(x[m][order], cols["stress_ratio"][m][order], marker="o", ms=3, lw=1.2,
                 label=f"measurement region {name}")
        line, = ax2.plot(x[m][order], cols["s1"][m][order] / 1e3, lw=1.2, label=f"{name} $\\sigma_1$")
        ax2.plot(x[m][order], cols["s3"][m][order] / 1e3, lw=1.2, ls="--", color=line.get_color(),
                 label=f"{name} $\\sigma_3$")
    if a.macro:
        mc, _ = read_csv(a.macro, frames=False)
        if mc and "stress_ratio" in mc:
            ax1.plot(100 * mc["axial_strain"], mc["stress_ratio"], color="k", lw=1.0,
                     label="boundary stress (macro.csv)")
    ax1.set_ylabel("stress ratio $(\\sigma_1-\\sigma_3)/(\\sigma_1+\\sigma_3)$")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    ax1.set_title("Internal stress in measurement regions (cf. Fig. 9b)", fontsize=10)
    ax2.set_ylabel("principal stress (kPa)")
    ax2.set_xlabel(xlabel)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7, ncol=3)
    save(fig, a.out)


def plot_fabric(a):
    cols, x, xlabel = load(a)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for name in ordered(cols["region"]):
        m = cols["region"] == name
        order = np.argsort(x[m])
        style = dict(color="k", lw=1.6) if name == "specimen" else dict(lw=1.2)
        ax.plot(x[m][order], cols["deviator"][m][order], marker="o", ms=3, label=name, **style)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("deviator fabric $\\phi_1 - \\phi_3$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Deviator fabric (cf. Fig. 15a,b)", fontsize=10)
    save(fig, a.out)


def plot_coordination(a):
    cols, x, xlabel = load(a)
    classes = [c for c in ordered(cols["class"]) if c != "all"]
    fig, axes = plt.subplots(1, 2 if classes else 1, figsize=(11 if classes else 6.5, 4.5), squeeze=False)
    ax = axes[0][0]
    for name in ordered(cols["region"]):
        m = (cols["region"] == name) & (cols["class"] == "all")
        order = np.argsort(x[m])
        style = dict(color="k") if name == "specimen" else {}
        line, = ax.plot(x[m][order], cols["Z"][m][order], marker="o", ms=3, lw=1.2, label=f"{name}", **style)
        ax.plot(x[m][order], cols["Z_mech"][m][order], lw=1.0, ls="--", color=line.get_color())
    ax.plot([], [], color="grey", ls="--", label="without rattlers ($Z_m$)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("coordination number $N$ (sphere–sphere contacts)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Coordination number (cf. Fig. 15c,d)", fontsize=10)
    if classes:
        ax = axes[0][1]
        region = "specimen" if "specimen" in set(cols["region"]) else ordered(cols["region"])[-1]
        for cl in classes:
            m = (cols["region"] == region) & (cols["class"] == cl)
            order = np.argsort(x[m])
            ax.plot(x[m][order], cols["Z"][m][order], marker="o", ms=3, lw=1.2, label=cl)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("coordination number $N$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"By sphere size, {region} (cf. Table 1)", fontsize=10)
    save(fig, a.out)


def nice(v):
    """A round number near v."""
    if not v > 0:
        return 1.0
    e = 10 ** math.floor(math.log10(v))
    for m in (1, 2, 5, 10):
        if m * e >= v * 0.7:
            return m * e
    return 10 * e


def plot_forces(a):
    cols, rows = read_csv(a.csv)
    if not rows:
        sys.exit(f"{a.csv}: no contacts above the threshold")
    zones = ordered(cols["zone"])
    fn = cols["fn"]
    fmax = np.nanmax(fn) if len(fn) else 1.0
    lw_max = 3.0
    step = int(cols["step"][0])
    eps = cols["axial_strain"][0]
    when = f"step {step}" + (f", $\\epsilon_a$ = {100 * eps:.2f} %" if math.isfinite(eps) else "")
    thr = cols["threshold_N"][0]
    # Network (Fig. 11): x-z view of all zones, x-y view per zone (top zone on top).
    nz = len(zones)
    fig = plt.figure(figsize=(10, 2.6 * max(nz, 2) + 0.6))
    gs = fig.add_gridspec(nz, 2, width_ratios=[1.3, 1])
    axz = fig.add_subplot(gs[:, 0])
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, name in enumerate(zones):
        m = cols["zone"] == name
        seg = np.stack([np.column_stack([cols["x1"][m], cols["z1"][m]]),
                        np.column_stack([cols["x2"][m], cols["z2"][m]])], axis=1)
        axz.add_collection(LineCollection(seg, linewidths=lw_max * fn[m] / fmax, colors=colors[i % len(colors)],
                                          label=name))
        ax = fig.add_subplot(gs[nz - 1 - i, 1])
        seg = np.stack([np.column_stack([cols["x1"][m], cols["y1"][m]]),
                        np.column_stack([cols["x2"][m], cols["y2"][m]])], axis=1)
        ax.add_collection(LineCollection(seg, linewidths=lw_max * fn[m] / fmax, colors=colors[i % len(colors)]))
        ax.autoscale()
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"{name}: x–y view ({int(m.sum())} contacts)", fontsize=9)
    axz.autoscale()
    axz.set_aspect("equal")
    axz.set_xlabel("x (m)")
    axz.set_ylabel("z (m)")
    axz.legend(fontsize=8, loc="upper right")
    fbar = nice(fmax / 2)
    axz.add_artist(axz.legend(handles=[Line2D([], [], color="k", lw=lw_max * fbar / fmax)],
                              labels=[f"{fbar:g} N (normal force)"], loc="lower right", fontsize=8))
    axz.legend(fontsize=8, loc="upper right")
    axz.set_title(f"x–z view; forces > {thr:.3g} N (mean + k sd)", fontsize=9)
    fig.suptitle(f"Strong contact force network ({when}), cf. Fig. 11", fontsize=10)
    save(fig, a.out)
    plt.close(fig)
    if not a.rose:
        return
    # Rose (Fig. 12): each force drawn through the origin, length = |f|, per zone and view.
    fig, axes = plt.subplots(nz, 2, figsize=(7, 3.2 * nz), squeeze=False)
    f = cols["f"]
    lim = 1.05 * np.nanmax(f)
    for i, name in enumerate(zones):
        m = cols["zone"] == name
        for j, (u, v, lu, lv) in enumerate([("fx", "fz", "x", "z"), ("fx", "fy", "x", "y")]):
            ax = axes[nz - 1 - i][j]
            fu, fv = cols[u][m], cols[v][m]
            seg = np.stack([np.column_stack([-fu, -fv]), np.column_stack([fu, fv])], axis=1)
            ax.add_collection(LineCollection(seg, linewidths=0.5, colors=colors[i % len(colors)]))
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_aspect("equal")
            ax.axhline(0, color="grey", lw=0.3)
            ax.axvline(0, color="grey", lw=0.3)
            ax.set_xlabel(f"$f_{lu}$ (N)")
            ax.set_ylabel(f"$f_{lv}$ (N)")
            ax.set_title(f"{name}: {lu}–{lv} view", fontsize=9)
    fig.suptitle(f"Contact force magnitude and orientation ({when}), cf. Fig. 12", fontsize=10)
    save(fig, a.rose)


def plot_rotations(a):
    cols, rows = read_csv(a.csv)
    if not rows:
        sys.exit(f"{a.csv}: no spheres")
    plane = rows[0]["plane"]
    u, v = ("rho", "z") if plane == "rz" else (plane[0], plane[1])
    mag = np.abs(cols["about_view"])
    cw = cols["clockwise"] > 0.5
    # A few free spheres (rattlers) spin a lot: scale by the 98th percentile and clip above
    # it, so that the pattern of the rest stays visible.
    mref = np.nanpercentile(mag, 98) if len(mag) else 1.0
    if not mref > 0:
        mref = 1.0
    smax = 14.0  # points: circle diameter at the 98th percentile
    size = (smax * np.minimum(mag / mref, 1.5)) ** 2
    fig, ax = plt.subplots(figsize=(6.5, 8.5 if plane in ("xz", "yz", "rz") else 7))
    ax.scatter(cols[u][cw], cols[v][cw], s=size[cw], facecolors="k", edgecolors="k", linewidths=0.4,
               label="clockwise")
    ax.scatter(cols[u][~cw], cols[v][~cw], s=size[~cw], facecolors="none", edgecolors="k", linewidths=0.4,
               label="counter-clockwise")
    ref = nice(mref / 2)
    ax.scatter([], [], s=(smax * ref / mref) ** 2, facecolors="none", edgecolors="grey",
               label=f"{ref:g} rad (sizes clipped at {1.5 * mref:.2g} rad)")
    ax.set_aspect("equal")
    ax.set_xlabel(f"{u} (m)")
    ax.set_ylabel(f"{v} (m)")
    e0, e1 = cols["from_strain"][0], cols["to_strain"][0]
    span = (f"$\\epsilon_a$ {abs(100 * e0) if abs(e0) < 5e-4 else 100 * e0:.1f} % to {100 * e1:.1f} %"
            if math.isfinite(e0) and math.isfinite(e1)
            else f"step {int(cols['from_step'][0])} to {int(cols['to_step'][0])}")
    about = "$-e_\\varphi$ (meridian view)" if plane == "rz" else f"the axis normal to the {u}–{v} plane"
    ax.set_title(f"Rotation about {about}, {span} (cf. Fig. 18)", fontsize=9)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.07), ncol=2)
    save(fig, a.out)


def plot_shape(a):
    cols, _ = read_csv(a.csv)
    if not cols:
        sys.exit(f"{a.csv}: no rows")
    frames = ordered(cols["frame"])
    if len(frames) > 6:
        pick = np.unique(np.round(np.linspace(0, len(frames) - 1, 6)).astype(int))
        frames = [frames[i] for i in pick]
    fig, ax = plt.subplots(figsize=(5.5, 7))
    cmap = plt.get_cmap("viridis")
    for i, fr in enumerate(frames):
        m = cols["frame"] == fr
        eps = cols["axial_strain"][m][0]
        label = (f"$\\epsilon_a$ = {100 * eps:.1f} %" if math.isfinite(eps) else f"step {int(cols['step'][m][0])}")
        c = cmap(i / max(1, len(frames) - 1))
        ax.plot(1e3 * cols["r_max"][m], 1e3 * cols["z_mid"][m], color=c, marker="o", ms=3, lw=1.2, label=label)
        ax.plot(1e3 * cols["r_mean"][m], 1e3 * cols["z_mid"][m], color=c, lw=0.8, ls=":")
    ax.plot([], [], color="grey", ls=":", label="mean of the outermost spheres")
    ax.set_xlabel("outer radius (mm): max of distance from axis + r")
    ax.set_ylabel("height (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Specimen shape (cf. Figs 6 and 8)", fontsize=10)
    save(fig, a.out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    for name in ("stress", "fabric", "coordination", "forces", "rotations", "shape"):
        s = sub.add_parser(name)
        s.add_argument("csv")
        s.add_argument("--out", required=True)
        s.add_argument("--from-step", type=int, help="leave out frames before this step")
        if name == "stress":
            s.add_argument("--macro")
        if name == "forces":
            s.add_argument("--rose")
    a = p.parse_args()
    global FROM_STEP
    FROM_STEP = a.from_step if a.what in ("stress", "fabric", "coordination", "shape") else None
    globals()["plot_" + a.what](a)


if __name__ == "__main__":
    main()
