#!/usr/bin/python3
"""Figures and tables of the Chung & Ooi (2011) impact benchmarks (docs/validation.md).

Reads the CSV files that ``chung_ooi OUTDIR`` writes and makes

* ``chung_ooi_test1_2_force_time.png`` (Fig. A): force-time histories of tests 1 and 2
  against the Hertz solution, with the residual;
* ``chung_ooi_test3_restitution.png`` (Fig. B): measured vs input restitution;
* ``chung_ooi_test4_oblique.png`` (Fig. C): tangential restitution, rebound spin and rebound
  angle against the incidence angle, with the digitised Chung & Ooi curves and the
  gross-sliding limits;
* ``chung_ooi_test5_tangential.png`` (Fig. E): normalised rebound spin and rebound angle of
  tiny spheres against the normalised incidence, with the digitised Chung & Ooi curves, the
  gross-sliding limits and, when run_chung_ooi.sh found LIGGGHTS, its run of the same model;
* ``chung_ooi_test6_spin.png`` (Fig. D): tangential restitution at the contact point (beta)
  and normalised rebound angle against the normalised incident angle, with the sliding and
  sticking limits, and test 8 (the same impact on a large sphere) beside test 6;

and a Markdown file with the measured tables of docs/validation.md (``--update-doc`` writes
them into the marked blocks of that file, so its numbers always come from a run).

Usage::

    /usr/bin/python3 tools/validation/plot_chung_ooi.py CSV_DIR [--fig-dir DIR] [--tables FILE]
        [--update-doc docs/validation.md]

Needs numpy and matplotlib (Debian's python3-numpy, python3-matplotlib).
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_FIG_DIR = os.path.normpath(os.path.join(HERE, "..", "..", "docs", "figures"))

# ---- Reference data (not measured here) ----------------------------------------------------
#
# Test 4, Chung & Ooi (2011) figures as digitised by Kratos DEMApplication
# (tests/DEM3D_chung_ooi_tests/test4_data/paper_data/benchmark4_graph{1,2,3}_ref.dat), rounded
# as tabulated in the project's research notes (validation.md section 1.3). The paper ran
# 5, 10, ..., 85 degrees; the digitised abscissae scatter around those values, so the nominal
# angles are used. omega' is negative in the paper's axes; magnitudes here.
T4_REF_THETA = [5, 10, 15, 20, 25, 30, 35, 40, 50, 60, 70, 80, 85]
T4_REF_ET = [0.948, 0.687, 0.624, 0.616, 0.634, 0.684, 0.737, 0.781, 0.845, 0.893, 0.932,
             0.966, 0.983]
T4_REF_W = [19.3, 213.0, 377.8, 510.6, 599.4, 616.5, 582.3, 544.8, 457.0, 357.5, 246.2,
            126.3, 63.1]
T4_REF_PHI = [3.76, -1.56, -5.54, -7.54, -7.54, -3.55, 3.43, 11.57, 29.35, 47.79, 64.58,
              78.70, 84.52]

# Test 6 beta vs 3.5 mu (1 + e) v_n / (R omega), Chung & Ooi (2011) figure as digitised by
# Kratos DEMApplication (tests/DEM3D_chung_ooi_tests/paper_data_5_to_8/benchmark8_graph1.dat,
# series "Sphere vs rigid surface (Test 6)").
T6_REF_X = [0.18717, 0.35829, 0.55080, 0.76471, 0.97861, 1.21390, 1.49198, 1.77005, 2.09091,
            2.51872, 2.98930, 3.63102, 4.50802, 5.77005, 7.84492, 11.90909, 23.99465]
T6_REF_BETA = [-0.8152, -0.6262, -0.4394, -0.2378, -0.0173, 0.0961, 0.1108, 0.0898, 0.0583,
               0.0058, -0.0488, -0.1034, -0.1391, -0.1622, -0.2042, -0.2588, -0.3386]

# Test 5: normalised rebound spin R w' / (mu v_n) against psi1 = v_t / (mu v_n), Chung & Ooi
# (2011) as digitised by Kratos DEMApplication
# (tests/DEM3D_chung_ooi_tests/paper_data_5_to_8/benchmark5_graph2.dat, series "Steel" and
# "Polyethylene"), rounded to 3 decimals.
T5_REF = {
    "steel": ([0.058, 0.353, 0.682, 0.994, 1.341, 1.688, 2.000, 2.329, 2.988, 3.318, 3.994,
               5.000, 6.006, 10.012, 20.000],
              [-0.106, -0.430, -0.820, -1.250, -1.664, -2.094, -2.524, -2.978, -3.904, -4.293,
               -4.837, -5.007, -5.006, -5.004, -4.991]),
    "polyethylene": ([0.075, 0.353, 0.682, 0.994, 1.341, 1.688, 2.017, 2.347, 3.023, 3.335,
                      4.012, 5.000, 6.006, 9.994, 20.000],
                     [-0.097, -0.438, -0.901, -1.331, -1.761, -2.216, -2.670, -3.116, -4.050,
                      -4.456, -4.934, -4.966, -4.958, -4.963, -4.942]),
}

# Inputs that the limits need (as in chung_ooi.cpp).
T4 = dict(mu=0.092, e=0.98, v=3.9, R=0.0025)
T5 = dict(mu=0.3, e=1.0, vn=5.0, R=1.0e-5)
T6 = dict(mu=0.4, e=0.5, vn=0.2, R=0.1)

plt.rcParams.update({
    "font.size": 10,
    "axes.labelsize": 10,
    "axes.titlesize": 10,
    "legend.fontsize": 8.5,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "lines.linewidth": 1.4,
    "savefig.dpi": 200,
    "axes.grid": True,
    "grid.alpha": 0.3,
})
COLOURS = ["tab:blue", "tab:red", "tab:green", "tab:purple"]


def read_csv(path):
    """Columns of a CSV as numpy arrays (floats where every value parses, else strings)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no rows")
    cols = {}
    for key in rows[0]:
        vals = [r[key] for r in rows]
        try:
            cols[key] = np.array([float(v) for v in vals])
        except ValueError:
            cols[key] = np.array(vals)
    return cols


def save(fig, out, name, rect=None):
    """Lays out, writes out/name and closes the figure; returns the path."""
    fig.tight_layout(rect=rect)
    path = os.path.join(out, name)
    fig.savefig(path)
    plt.close(fig)
    return path


def subset(cols, mask):
    return {k: v[mask] for k, v in cols.items()}


def unique_in_order(a):
    seen = []
    for x in a:
        if x not in seen:
            seen.append(x)
    return seen


def sliding_onset_deg():
    return math.degrees(math.atan(3.5 * T4["mu"] * (1 + T4["e"])))


# ---- Fig. A: tests 1 and 2 --------------------------------------------------------------------


def fig_force_time(d, out):
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 5.6), sharex="col",
                             gridspec_kw=dict(height_ratios=[3, 1.2]))
    titles = {1: "Test 1: two spheres\n$v_{rel}$ = 20 m/s, R = 10 mm",
              2: "Test 2: sphere on a rigid plane\nv = 0.2 m/s, R = 0.1 m"}
    for col, test in enumerate((1, 2)):
        h = d[f"test{test}"]
        ax, axr = axes[0, col], axes[1, col]
        for k, case in enumerate(unique_in_order(h["case"])):
            c = subset(h, h["case"] == case)
            t_us = c["t"] * 1e6
            step = max(1, len(t_us) // 40)
            ax.plot(t_us, c["hertz_force"] / 1e3, "-", color=COLOURS[k], lw=1.2,
                    label=f"Hertz, {case}")
            ax.plot(t_us[::step], c["force"][::step] / 1e3, "o", ms=3.5, mfc="none",
                    color=COLOURS[k], label=f"DEM, {case}")
            fmax = np.max(c["hertz_force"])
            axr.plot(t_us, (c["force"] - c["hertz_force"]) / fmax * 1e6, "-",
                     color=COLOURS[k], lw=1.0, label=case)
        ax.set_title(titles[test])
        ax.set_ylabel("Normal force F (kN)")
        ax.set_ylim(0, 1.3 * np.max(h["hertz_force"]) / 1e3)
        ax.legend(loc="upper center", ncol=2, frameon=False, columnspacing=1.0)
        axr.set_xlabel("Time since first contact t (µs)")
        axr.set_ylabel(r"$(F-F_H)/F_{H,max}$ ($10^{-6}$)")
        axr.set_xlim(left=0)
    return save(fig, out, "chung_ooi_test1_2_force_time.png")


# ---- Fig. B: test 3 ----------------------------------------------------------------------------


def fig_restitution(d, out):
    t3 = d["test3"]
    fig, (ax, axr) = plt.subplots(1, 2, figsize=(7.2, 3.3))
    ax.plot([0, 1.05], [0, 1.05], "k-", lw=0.9, label="identity $e_{out} = e_{in}$")
    marks = ["o", "s"]
    for k, m in enumerate(unique_in_order(t3["material"])):
        c = subset(t3, t3["material"] == m)
        ax.plot(c["e_in"], c["e_out"], marks[k], ms=5, mfc="none", color=COLOURS[k],
                label=f"DEM, {m}")
        axr.plot(c["e_in"], c["abs_err"] * 1e5, marks[k] + "-", ms=4, mfc="none",
                 color=COLOURS[k], label=m)
    ax.set_xlabel("Input coefficient of restitution $e_{in}$")
    ax.set_ylabel("Measured $e_{out} = v_n'/v_n$")
    ax.set_xlim(0, 1.05)
    ax.set_ylim(0, 1.05)
    ax.set_aspect("equal")
    ax.legend(loc="upper left", frameon=False)
    ax.set_title("Test 3: normal impact on a rigid plane, 3.9 m/s")
    axr.axhline(0, color="k", lw=0.8)
    axr.set_xlabel("Input coefficient of restitution $e_{in}$")
    axr.set_ylabel(r"$e_{out} - e_{in}$ ($10^{-5}$)")
    axr.legend(frameon=False)
    axr.set_title("Deviation from the identity")
    return save(fig, out, "chung_ooi_test3_restitution.png")


# ---- Fig. C: test 4 ----------------------------------------------------------------------------


def fig_oblique(d, out):
    t4, r4 = d["test4"], d["test4_ref"]
    th = t4["theta_deg"]
    th_s = sliding_onset_deg()
    lim_th = np.linspace(th_s, 89.0, 300)
    mu, e, v, R = T4["mu"], T4["e"], T4["v"], T4["R"]
    rad = np.radians(lim_th)
    lim = {
        "e_t": 1 - mu * (1 + e) / np.tan(rad),
        "omega": 2.5 * mu * (1 + e) * v * np.cos(rad) / R,
        "phi": np.degrees(np.arctan((np.tan(rad) - 3.5 * mu * (1 + e)) / e)),
    }
    # (key, DEM column, limit column, digitised values, y label, deviation label)
    panels = [
        ("e_t", "e_t", "e_t_lim", T4_REF_ET, "Tangential restitution $e_t = v_t'/v_t$",
         r"$\Delta e_t$"),
        ("omega", "omega_mag", "omega_lim", T4_REF_W, r"Rebound spin $|\omega'|$ (rad/s)",
         r"$\Delta|\omega'|$ (rad/s)"),
        ("phi", "rebound_angle_deg", "rebound_angle_lim_deg", T4_REF_PHI,
         "Rebound angle at contact point (deg)", "Δ angle (deg)"),
    ]
    fig, axes = plt.subplots(2, 3, figsize=(10.5, 5.6), sharex=True,
                             gridspec_kw=dict(height_ratios=[2.3, 1]))
    sl = t4["gross_sliding"] > 0.5
    ref_idx = [int(np.nonzero(r4["theta_deg"] == a)[0][0]) for a in T4_REF_THETA]
    for k, (key, col, lcol, ref, ylabel, dlabel) in enumerate(panels):
        ax, axd = axes[0, k], axes[1, k]
        ax.plot(th, t4[col], "o", ms=3.5, color="tab:blue", zorder=3,
                label="DEM (this code), 2° steps")
        ax.plot(T4_REF_THETA, ref, "s", ms=6.5, mfc="none", mec="k", mew=1.1, zorder=5,
                label="Chung & Ooi (2011), digitised")
        ax.plot(lim_th, lim[key], "--", color="tab:red", lw=1.3, zorder=4,
                label="gross-sliding limit (rigid body)")
        ax.set_ylabel(ylabel)
        axd.axhline(0, color="k", lw=0.8)
        axd.plot(T4_REF_THETA, r4[col][ref_idx] - np.array(ref), "s-", ms=4.5, mfc="none",
                 color="k", lw=0.9, label="DEM − digitised")
        axd.plot(th[sl], t4[col][sl] - t4[lcol][sl], "o-", ms=3, color="tab:red", lw=0.9,
                 label="DEM − sliding limit")
        axd.set_ylabel(dlabel)
        axd.set_xlabel("Incidence angle θ (deg)")
        for a in (ax, axd):
            a.axvline(th_s, color="0.5", ls=":", lw=1.0)
            a.set_xlim(0, 90)
            a.set_xticks(range(0, 91, 15))
    axes[0, 0].set_ylim(0.5, 1.02)
    axes[0, 1].set_ylim(bottom=0)
    axes[0, 2].set_ylim(-15, 90)
    axes[0, 2].text(th_s + 1.5, 70, f"rigid-body\nsliding onset\n{th_s:.1f}°", fontsize=8,
                    color="0.35")
    h, lab = axes[0, 0].get_legend_handles_labels()
    hd, labd = axes[1, 0].get_legend_handles_labels()
    fig.legend(h + hd, lab + labd, loc="lower center", ncol=5, frameon=False, fontsize=8.5)
    fig.suptitle("Test 4: oblique impact of an Al-oxide sphere on a rigid plane "
                 "(3.9 m/s, e = 0.98, μ = 0.092)", fontsize=10)
    return save(fig, out, "chung_ooi_test4_oblique.png", rect=(0, 0.05, 1, 1))


# ---- Fig. E: test 5 ----------------------------------------------------------------------------


def fig_tangential(d, out):
    t5, lg = d["test5"], d.get("test5_liggghts")
    k = 3.5 * (1 + T5["e"])
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(9.6, 3.9))
    marks = {"steel": "o", "polyethylene": "s"}
    for c_i, m in enumerate(unique_in_order(t5["material"])):
        c = subset(t5, t5["material"] == m)
        col = COLOURS[c_i]
        ax.plot(c["psi1"], c["norm_spin"], marks[m] + "-", ms=4, mfc="none", color=col,
                label=f"DEM (this code), {m}")
        ax2.plot(c["psi1"], c["psi2"], marks[m] + "-", ms=4, mfc="none", color=col,
                 label=f"DEM (this code), {m}")
        ref_x, ref_y = T5_REF[m]
        ax.plot(ref_x, ref_y, marks[m], ms=6, color="k", mfc="k" if c_i == 0 else "none",
                label=f"Chung & Ooi (2011) {m}, digitised")
        if lg is not None:
            g = subset(lg, lg["material"] == m)
            ax.plot(g["psi1"], g["norm_spin"], "+", ms=8, color=col, mew=1.2,
                    label=f"LIGGGHTS 3.8, same model, {m}")
            ax2.plot(g["psi1"], g["psi2"], "+", ms=8, color=col, mew=1.2,
                     label=f"LIGGGHTS 3.8, {m}")
    xs = np.linspace(0, 14.5, 200)
    ax.axhline(-2.5 * (1 + T5["e"]), color="tab:red", ls="--", lw=1.2,
               label="gross sliding: −2.5(1+e)")
    ax2.plot(xs[xs >= k], xs[xs >= k] - k, "--", color="tab:red", lw=1.2,
             label=f"gross sliding: ψ₁ − {k:g}")
    ax.set_xlabel(r"Normalised incidence $\psi_1 = v_t/(\mu v_n)$")
    ax.set_ylabel(r"Normalised rebound spin $R\omega'/(\mu v_n)$")
    ax.set_xlim(0, 14.5)
    ax.set_ylim(-6, 0.5)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9, edgecolor="none")
    ax.set_title("(a) rebound spin")
    ax2.set_xlabel(r"Normalised incidence $\psi_1 = v_t/(\mu v_n)$")
    ax2.set_ylabel(r"Rebound angle $\psi_2 = (v_t' + R\omega')/(\mu v_n')$")
    ax2.set_xlim(0, 14.5)
    ax2.legend(loc="upper left", fontsize=7, frameon=False)
    ax2.set_title("(b) rebound direction of the contact point")
    fig.suptitle("Test 5: oblique impact of 0.01 mm spheres on a rigid plane "
                 "($v_n$ = 5 m/s, e = 1, μ = 0.3)", fontsize=10)
    return save(fig, out, "chung_ooi_test5_tangential.png")


# ---- Fig. D: tests 6 and 8 ---------------------------------------------------------------------


def fig_spin(d, out):
    t6 = d["test6"]
    mu, e = T6["mu"], T6["e"]
    k = 3.5 * mu * (1 + e)
    nia = t6["norm_incident_angle"]
    x = np.geomspace(0.05, 20, 400)
    beta_slide = k / x - 1
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.7))
    ax.semilogx(nia, t6["beta"], "o-", ms=4, color="tab:blue", label="DEM (this code)")
    t8, lg = d["test8"], d.get("test6_liggghts")
    ax.semilogx(t8["norm_incident_angle"], t8["beta"], "x", ms=6, color="tab:orange",
                label="DEM, test 8: on a sphere of 5R")
    if lg is not None:
        ax.semilogx(lg["norm_incident_angle"], lg["beta"], "+", ms=9, color="tab:purple",
                    mew=1.2, label="LIGGGHTS 3.8, same model, test 6")
    ax.semilogx(k / np.array(T6_REF_X), T6_REF_BETA, "s", ms=5, mfc="none", mec="k",
                label="Chung & Ooi (2011) test 6, digitised")
    ax.semilogx(x, beta_slide, "--", color="tab:red", label="sliding limit")
    ax.axhline(e, color="tab:green", ls="-.", lw=1.2, label=f"sticking limit β = e = {e}")
    ax.set_ylim(-1.0, 1.3)
    ax.set_xlim(0.05, 20)
    ax.set_xlabel(r"Normalised incident angle $R\omega/|v_n|$")
    ax.set_ylabel(r"Tangential restitution at contact point β")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9, edgecolor="none")
    ax.set_title("(a) β = −(v$_t$' + Rω')/(Rω)")
    xs = np.linspace(0, 11, 200)
    ax2.plot(nia, t6["norm_rebound_angle"], "o-", ms=4, color="tab:blue",
             label="DEM (this code)")
    ax2.plot(t8["norm_incident_angle"], t8["norm_rebound_angle"], "x", ms=6, color="tab:orange",
             label="DEM, test 8")
    if lg is not None:
        ax2.plot(lg["norm_incident_angle"], lg["norm_rebound_angle"], "+", ms=9,
                 color="tab:purple", mew=1.2, label="LIGGGHTS 3.8, test 6")
    ax2.plot(xs, (xs - k) / e, "--", color="tab:red", label="sliding limit")
    ax2.plot(xs, -xs, "-.", color="tab:green", label="sticking limit (β = e)")
    ax2.set_xlim(0, 11)
    ax2.set_ylim(-4, 18)
    ax2.set_xlabel(r"Normalised incident angle $R\omega/|v_n|$")
    ax2.set_ylabel(r"Normalised rebound angle $(v_t' + R\omega')/v_n'$")
    ax2.legend(loc="upper left", frameon=False, fontsize=8)
    ax2.set_title("(b) rebound direction of the contact point")
    fig.suptitle("Tests 6 and 8: spinning Al-alloy sphere on a rigid plane and on a sphere of 5R "
                 "and 1000 ρ ($v_n$ = 0.2 m/s, e = 0.5, μ = 0.4)", fontsize=10)
    return save(fig, out, "chung_ooi_test6_spin.png")


# ---- Tables --------------------------------------------------------------------------------


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def tables(d):
    """The measured tables as {name: Markdown}."""
    s = {}
    sm = d["summary"]
    rows = []
    for i in range(len(sm["case"])):
        rows.append([
            f"{int(sm['test'][i])}", sm["case"][i], f"{sm['dt'][i]:.0e}",
            f"{int(sm['contact_steps'][i])}",
            f"{sm['peak_force'][i] / 1e3:.4f} / {sm['hertz_peak_force'][i] / 1e3:.4f}",
            f"{sm['peak_force_rel_err'][i]:+.1e}",
            f"{sm['max_overlap'][i] * 1e6:.3f} / {sm['hertz_max_overlap'][i] * 1e6:.3f}",
            f"{sm['max_overlap_rel_err'][i]:+.1e}",
            f"{sm['duration'][i] * 1e6:.3f} / {sm['hertz_duration'][i] * 1e6:.3f}",
            f"{sm['duration_rel_err'][i]:+.1e}",
            f"{sm['curve_max_abs_err_over_fmax'][i]:.1e}",
            f"{sm['energy_ratio'][i] - 1:+.1e}",
        ])
    s["t12"] = "Measured (DEM / Hertz):\n\n" + md_table(
        ["test", "case", "dt (s)", "steps in contact", "F_max (kN)", "err", "δ_max (µm)",
         "err", "t_c (µs)", "err", "max over t of abs(F − F_H)/F_H,max", "ΔE_kin/E_kin"], rows)

    t3 = d["test3"]
    mats = unique_in_order(t3["material"])
    rows = []
    for ein in unique_in_order(list(t3["e_in"])):
        r = [f"{ein:.1f}"]
        for m in mats:
            c = subset(t3, (t3["material"] == m) & (t3["e_in"] == ein))
            r += [f"{c['e_out'][0]:.5f}", f"{c['abs_err'][0]:+.1e}"]
        rows.append(r)
    hdr = ["e_in"]
    for m in mats:
        hdr += [f"e_out {m}", "e_out − e_in"]
    worst = np.max(np.abs(t3["abs_err"]))
    s["t3"] = md_table(hdr, rows) + f"\nLargest |e_out − e_in| = {worst:.1e}.\n"

    t4 = d["test4"]
    m = (t4["theta_deg"] >= 40) & (t4["theta_deg"] <= 85)
    c = subset(t4, m)
    et_err = np.max(np.abs(c["e_t"] / c["e_t_lim"] - 1))
    w_err = np.max(np.abs(c["omega_mag"] / c["omega_lim"] - 1))
    phi_err = np.max(np.abs(c["rebound_angle_deg"] - c["rebound_angle_lim_deg"]))
    en = t4["e_n"]
    s["t4lim"] = (
        "Between 40 and 85° (2° grid), against the gross-sliding limits: largest relative "
        f"deviation of e_t {et_err:.1e}, of the spin magnitude {w_err:.1e}; largest "
        f"deviation of the rebound angle {phi_err:.3f}°. Normal restitution over 2–88°: "
        f"{en.min():.5f} … {en.max():.5f}.\n")
    r4 = d["test4_ref"]
    rows = []
    for i, th in enumerate(T4_REF_THETA):
        j = int(np.nonzero(r4["theta_deg"] == th)[0][0])
        sliding = r4["gross_sliding"][j] > 0.5
        lim = (lambda key, fmt: format(r4[key][j], fmt) if sliding else "–")
        rows.append([
            f"{th}",
            f"{r4['e_t'][j]:.3f}", f"{T4_REF_ET[i]:.3f}", lim("e_t_lim", ".3f"),
            f"{r4['e_t'][j] - T4_REF_ET[i]:+.3f}",
            f"{r4['omega_mag'][j]:.1f}", f"{T4_REF_W[i]:.1f}", lim("omega_lim", ".1f"),
            f"{r4['omega_mag'][j] - T4_REF_W[i]:+.1f}",
            f"{r4['rebound_angle_deg'][j]:.2f}", f"{T4_REF_PHI[i]:.2f}",
            lim("rebound_angle_lim_deg", ".2f"),
            f"{r4['rebound_angle_deg'][j] - T4_REF_PHI[i]:+.2f}",
        ])
    s["t4ref"] = (
        "At the paper's angles (DEM, digitised Chung & Ooi = ref, gross-sliding limit where it "
        "applies, Δ = DEM − ref):\n\n" +
        md_table(["θ (°)", "e_t", "ref", "limit", "Δ", "ω' magnitude (rad/s)", "ref", "limit",
                  "Δ", "angle (°)", "ref", "limit", "Δ"], rows))

    t6 = d["test6"]
    k = 3.5 * T6["mu"] * (1 + T6["e"])
    ref_at = np.interp(np.log(t6["x_beta"]), np.log(T6_REF_X), T6_REF_BETA)
    rows = []
    for i in range(len(t6["omega_in"])):
        sliding = t6["beta_sliding_limit"][i] < T6["e"]
        nra_lim = (t6["norm_rebound_sliding_limit"][i] if sliding
                   else t6["norm_rebound_sticking_limit"][i])
        rows.append([
            f"{t6['omega_in'][i]:g}", f"{t6['norm_incident_angle'][i]:.3f}",
            f"{t6['x_beta'][i]:.3f}", f"{t6['beta'][i]:+.4f}",
            f"{t6['beta_limit'][i]:+.3f} ({'sliding' if sliding else 'sticking'})",
            f"{ref_at[i]:+.3f}", f"{t6['beta'][i] - ref_at[i]:+.3f}",
            f"{t6['norm_rebound_angle'][i]:+.3f}", f"{nra_lim:+.3f}",
            f"{t6['e_n'][i]:.4f}",
        ])
    s["t6"] = ("x = 3.5μ(1+e)v_n/(Rω); β limit = sliding limit x − 1 capped at the sticking "
               "limit e; ref = digitised Chung & Ooi β interpolated in log x:\n\n" +
               md_table(["ω (rad/s)", "Rω/v_n", "x", "β", "β limit", "ref", "β − ref",
                         "norm. rebound angle", "its limit", "e_n"], rows))
    sl = t6["x_beta"] < 1
    s["t6sum"] = (
        f"Gross sliding (x < 1, {int(sl.sum())} spins): largest |β − limit| = "
        f"{np.max(np.abs(t6['beta'][sl] - t6['beta_sliding_limit'][sl])):.3f}. Largest "
        f"|β − ref| over all spins = {np.max(np.abs(t6['beta'] - ref_at)):.3f}. "
        f"(3.5μ(1+e) = {k:.2f}.)")
    lg6 = d.get("test6_liggghts")
    if lg6 is not None:
        s["t6sum"] += (
            f" Against LIGGGHTS 3.8 (`hertz tangential history`, the same time step), over all "
            f"{len(lg6['beta'])} spins: largest |Δβ| = "
            f"{np.max(np.abs(t6['beta'] - lg6['beta'])):.1e}, largest |Δ rebound angle| = "
            f"{np.max(np.abs(t6['norm_rebound_angle'] - lg6['norm_rebound_angle'])):.1e}.")
    s["t6sum"] += "\n"

    t5, lg = d["test5"], d.get("test5_liggghts")
    rows = []
    sl_spin = sl_psi2 = 0.0
    for m in unique_in_order(t5["material"]):
        c = subset(t5, t5["material"] == m)
        ref_x, ref_y = T5_REF[m]
        ref = np.interp(c["psi1"], ref_x, ref_y)
        sl = c["gross_sliding"] > 0.5
        sl_spin = max(sl_spin, np.max(np.abs(c["norm_spin"][sl] - c["norm_spin_sliding_limit"][sl])))
        sl_psi2 = max(sl_psi2, np.max(np.abs(c["psi2"][sl] - c["psi2_sliding_limit"][sl])))
        g = subset(lg, lg["material"] == m) if lg is not None else None
        for i in range(len(c["psi1"])):
            rows.append([
                m, f"{c['vt_in'][i]:g}", f"{c['psi1'][i]:.3f}", f"{c['norm_spin'][i]:+.4f}",
                f"{g['norm_spin'][i]:+.4f}" if g is not None else "–", f"{ref[i]:+.3f}",
                f"{c['norm_spin'][i] - ref[i]:+.3f}", f"{c['psi2'][i]:+.4f}",
                f"{g['psi2'][i]:+.4f}" if g is not None else "–", f"{c['e_n'][i]:.5f}",
                f"{int(c['contact_steps'][i])}"])
    s["t5"] = ("ref = digitised Chung & Ooi spin interpolated in ψ₁ (beyond 20 its last "
               "value); LIGGGHTS = Debian's LIGGGHTS 3.8 with `hertz tangential history` at "
               "the same time step:\n\n" +
               md_table(["material", "v_t (m/s)", "ψ₁", "Rω'/(μv_n)", "LIGGGHTS", "ref",
                         "DEM − ref", "ψ₂", "LIGGGHTS", "e_n", "steps in contact"], rows))
    summ = (f"Gross sliding (ψ₁ ≥ 7): largest |Rω'/(μv_n) + 5| = {sl_spin:.3f}, largest "
            f"|ψ₂ − (ψ₁ − 7)| = {sl_psi2:.3f}.")
    if lg is not None:
        d_spin = np.max(np.abs(t5["norm_spin"] - lg["norm_spin"]))
        d_psi2 = np.max(np.abs(t5["psi2"] - lg["psi2"]))
        summ += (f" Against LIGGGHTS, over all {len(t5['psi1'])} impacts: largest difference "
                 f"{d_spin:.1e} in the spin and {d_psi2:.1e} in ψ₂.")
    s["t5sum"] = summ + "\n"

    t8 = d["test8"]
    sl = t8["x_beta"] < 1
    s["t8"] = (
        f"Over the {len(t8['omega_in'])} spins: gross sliding (x < 1, {int(sl.sum())} spins) "
        f"largest |β − (x − 1)| = "
        f"{np.max(np.abs(t8['beta'][sl] - t8['beta_sliding_limit'][sl])):.3f}; against this "
        f"code's test 6 (the rigid plane) largest |β₈ − β₆| = "
        f"{np.max(np.abs(t8['beta'] - t6['beta'])):.1e} and |ψ₈ − ψ₆| (normalised rebound "
        f"angle) = {np.max(np.abs(t8['norm_rebound_angle'] - t6['norm_rebound_angle'])):.1e}; "
        f"normal restitution {t8['e_n'].min():.4f} … {t8['e_n'].max():.4f}.\n")

    t7 = d["test7"]
    s["t7"] = (
        f"Measured over {len(t7['omega_in'])} spins ({t7['omega_in'].min():g}–"
        f"{t7['omega_in'].max():g} rad/s): largest relative change of either spin "
        f"{t7['omega_rel_change_max'].max():.1e}; largest tangential c.o.m. speed after "
        f"impact {max(t7['vt1_out'].max(), t7['vt2_out'].max()):.1e} m/s; normal restitution "
        f"{t7['e_n'].min():.5f} … {t7['e_n'].max():.5f}.\n")
    return s


def update_doc(path, sections):
    """Replaces each block between <!-- chung_ooi:NAME begin --> and <!-- chung_ooi:NAME end -->
    in the Markdown file by the measured section NAME."""
    with open(path) as f:
        text = f.read()
    for name, body in sections.items():
        begin, end = f"<!-- chung_ooi:{name} begin -->", f"<!-- chung_ooi:{name} end -->"
        i, j = text.find(begin), text.find(end)
        if i < 0 or j < i:
            sys.exit(f"{path}: no block {begin} ... {end}")
        text = text[:i + len(begin)] + "\n" + body.rstrip("\n") + "\n" + text[j:]
    with open(path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv_dir", help="folder with the CSV files of chung_ooi")
    ap.add_argument("--fig-dir", default=DEFAULT_FIG_DIR,
                    help="where the PNG files go (default: docs/figures)")
    ap.add_argument("--tables", help="Markdown file for the tables (default: CSV_DIR/tables.md)")
    ap.add_argument("--update-doc", metavar="MD",
                    help="also write the tables into the marked blocks of this Markdown file "
                    "(docs/validation.md)")
    a = ap.parse_args()
    names = {"test1": "test1.csv", "test2": "test2.csv", "summary": "test1_2_summary.csv",
             "test3": "test3.csv", "test4": "test4.csv", "test4_ref": "test4_ref_angles.csv",
             "test5": "test5.csv", "test6": "test6.csv", "test7": "test7.csv",
             "test8": "test8.csv"}
    d = {}
    for key, name in names.items():
        path = os.path.join(a.csv_dir, name)
        if not os.path.exists(path):
            sys.exit(f"missing {path}: run chung_ooi {a.csv_dir} first")
        d[key] = read_csv(path)
    # Written by run_chung_ooi.sh when LIGGGHTS is installed (optional): the velocity and
    # spin after each impact, in the order of test5.csv and test6.csv.
    lg = os.path.join(a.csv_dir, "test5_liggghts.csv")
    if os.path.exists(lg):
        g, t5 = read_csv(lg), d["test5"]
        if len(g["vx"]) != len(t5["psi1"]):
            sys.exit(f"{lg}: {len(g['vx'])} rows, test5.csv has {len(t5['psi1'])}")
        r, mu = T5["R"], T5["mu"]
        d["test5_liggghts"] = {"material": g["material"], "psi1": t5["psi1"],
                               "norm_spin": -r * g["wy"] / (mu * T5["vn"]),
                               "psi2": (g["vx"] - r * g["wy"]) / (mu * g["vz"])}
    lg = os.path.join(a.csv_dir, "test6_liggghts.csv")
    if os.path.exists(lg):
        g, r = read_csv(lg), T6["R"]
        if len(g["vx"]) != len(d["test6"]["beta"]):
            sys.exit(f"{lg}: {len(g['vx'])} rows, test6.csv has {len(d['test6']['beta'])}")
        vc = g["vy"] + r * g["wx"]
        d["test6_liggghts"] = {"norm_incident_angle": r * g["omega_in"] / T6["vn"],
                               "beta": -vc / (r * g["omega_in"]),
                               "norm_rebound_angle": vc / g["vz"]}
    os.makedirs(a.fig_dir, exist_ok=True)
    for f in (fig_force_time, fig_restitution, fig_oblique, fig_tangential, fig_spin):
        print(f(d, a.fig_dir))
    tpath = a.tables or os.path.join(a.csv_dir, "tables.md")
    sections = tables(d)
    with open(tpath, "w") as f:
        f.write("\n".join(sections.values()))
    print(tpath)
    if a.update_doc:
        update_doc(a.update_doc, sections)
        print(a.update_doc)


if __name__ == "__main__":
    main()
