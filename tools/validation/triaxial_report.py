#!/usr/bin/python3
"""The triaxial validation report: the paper's values against ours, with plots like Figs 4-8
of Cui, O'Sullivan & O'Neill (2007).

    triaxial_report.py RUNS_DIR [--doc docs/validation.md] [--figures docs/figures]

RUNS_DIR holds one output folder per scene of scenes/triaxial/ (named as the scene file),
each with summary.json, macro.csv and dump.bin. Rewrites the part of the doc between the
markers <!-- triaxial:begin --> and <!-- triaxial:end --> and writes the figures.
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

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import demdump  # noqa: E402

BEGIN, END = "<!-- triaxial:begin -->", "<!-- triaxial:end -->"

# (scene, quantity, paper value(s) in degrees, tolerance in degrees, note): SPEC.md §5.
TARGETS = [
    ("mono-periodic", "phi_peak_deg", [19.2], 1.0, "no area correction"),
    ("mono-periodic", "phi_peak_area_corrected_deg", [16.1, 17.4], 0.5,
     "area corrected (paper: 17.4 and 16.1 for two specimens)"),
    ("poly-periodic", "phi_peak_deg", [20.0, 20.1], 1.0, "no area correction"),
    ("poly-periodic", "phi_peak_area_corrected_deg", [15.9, 16.2], 0.5, "area corrected"),
    ("walls-fbd0", "phi_peak_area_corrected_deg", [15.2], 1.5, "rigid radial walls, fbd 0"),
    ("walls-fbd0.096", "phi_peak_area_corrected_deg", [18.1], 1.5,
     "rigid radial walls, fbd 0.096"),
    ("walls-fbd0.228", "phi_peak_area_corrected_deg", [20.0], 1.5,
     "rigid radial walls, fbd 0.228"),
]
TABLE1 = {  # axial strain %: (mono e, mono N, poly e, poly N)
    3.1: (0.567, 5.67, 0.557, 5.64), 6.1: (0.563, 5.69, 0.562, 5.59),
    9.2: (0.584, 5.69, 0.570, 5.53), 12.2: (0.589, 5.68, 0.569, 5.57)}


def load(runs, name):
    d = os.path.join(runs, name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        return None
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(d, "macro.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    s["macro"] = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}
    s["dir"] = d
    return s


def band(value, paper, tol):
    lo, hi = min(paper) - tol, max(paper) + tol
    diff = 0.0 if lo + tol <= value <= hi - tol else min(abs(value - p) for p in paper)
    return diff, lo <= value <= hi


def curve(ax, s, key, label, **kw):
    m = s["macro"]
    ax.plot(100 * m["axial_strain"], m[key], label=label, lw=1.1, **kw)


# Fig. 7's walls from the specimen expanded at the periodic quadrant's friction (optional runs).
FRICTION_WALLS = ["walls-fbd0-friction", "walls-fbd0.096-friction", "walls-fbd0.228-friction"]
# Fig. 7's peaks in the paper (area corrected), drawn on both Fig. 7 plots.
FIG7_PAPER = [(15.2, "paper 15.2° (fbd 0)"), (17.4, "17.4° periodic"), (18.1, "18.1° (0.096)"),
              (20.0, "20.0° (0.228)")]


def figure_sweep(runs, names, labels, key, title, out, paper_lines=(), first_right=False):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for n, lab in zip(names, labels):
        s = load(runs, n)
        if s:
            curve(ax, s, key, lab)
    # Labels alternate between the left and the right end, so that close lines stay legible.
    x_right = 0.99 * ax.get_xlim()[1]
    for k, (d, lab) in enumerate(sorted(paper_lines)):
        ax.axhline(math.sin(math.radians(d)), ls=":", lw=0.8, color="grey")
        left = (k + first_right) % 2 == 0
        ax.text(0.3 if left else x_right, math.sin(math.radians(d)) + 0.003, lab, fontsize=7,
                color="grey", ha="left" if left else "right")
    ax.set_xlabel("axial strain (%)")
    ax.set_ylabel(r"$(\sigma_1-\sigma_3)/(\sigma_1+\sigma_3)$" +
                  (" (area corrected)" if "area" in key else ""))
    ax.set_title(title, fontsize=10)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def profile(dump_path, dz):
    """Outer radius of the specimen against height at the last frame: per band of height dz
    the largest distance of a sphere surface from the axis."""
    last = None
    for fr in demdump.open_dump(dump_path):
        last = fr
    rho = np.hypot(last.x, last.y) + last.radius
    z = last.z
    edges = np.arange(z.min(), z.max() + dz, dz)
    zc, rc = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (z >= a) & (z < b)
        if sel.any():
            zc.append(0.5 * (a + b))
            rc.append(rho[sel].max())
    return np.array(zc), np.array(rc), last.step


def figure_shapes(runs, names, labels, title, out):
    fig, ax = plt.subplots(figsize=(4.8, 5.6))
    for n, lab in zip(names, labels):
        s = load(runs, n)
        if not s or not os.path.exists(os.path.join(s["dir"], "dump.bin")):
            continue
        zc, rc, _ = profile(os.path.join(s["dir"], "dump.bin"), 0.005)
        ax.plot(1000 * rc, 1000 * zc, lw=1.2,
                label=f"{lab} ({100 * s.get('final_axial_strain', 0):.0f}% axial strain)")
    ax.set_xlabel("outer radius of the specimen (mm)")
    ax.set_ylabel("height (mm)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def envelope_peaks(s):
    """Peak angles with sigma1 over the envelope cross-section instead (sigma3 = p)."""
    m = s["macro"]
    p = m["sigma3_Pa"]
    out = []
    for area in (m["envelope_area_m2"][0], m["envelope_area_m2"]):
        s1 = m["bottom_force_N"] / area
        out.append(math.degrees(math.asin(float(np.max((s1 - p) / (s1 + p))))))
    return out


def at_strain(s, eps_pct, key):
    m = s["macro"]
    return float(np.interp(eps_pct / 100.0, m["axial_strain"], m[key]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs")
    ap.add_argument("--doc", default="docs/validation.md")
    ap.add_argument("--figures", default="docs/figures")
    a = ap.parse_args()
    os.makedirs(a.figures, exist_ok=True)
    fig = lambda n: os.path.join(a.figures, n)  # noqa: E731
    rel = lambda p: os.path.relpath(p, os.path.dirname(os.path.abspath(a.doc)))  # noqa: E731

    L = [BEGIN, "", "## Triaxial tests against the paper (issue 5)", "",
         f"Generated by `tools/validation/triaxial_report.py {a.runs}` from the runs of "
         "`tools/validation/run_triaxial.sh` (scenes/triaxial/; every scene is written by "
         "scenes/triaxial/make_scenes.py). Stresses are forces over the cross-section of the "
         "surface S' the membrane loads and sigma3 is the membrane pressure; the void ratio is "
         "over the outer envelope of the membrane spheres (docs/triaxial.md). Run time is the step "
         "loop's wall clock as summary.json records it: runs made while the 2 cores were shared "
         "(with other runs, builds) take several times longer. Every scene uses the membrane's "
         "zone per patch of the surface (`[membrane].envelope = \"patch\"`, the default since "
         "17 December 2026) and a specimen generated with the same rule; the `-band` scenes "
         "repeat runs with the earlier rule, per height band, for comparison "
         "(docs/validation.md, \"The full cylinder\").", "",
         "| scene | quantity | paper | ours | difference | within target | "
         "spheres | e0 | run time | threads |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, key, paper, tol, note in TARGETS:
        s = load(a.runs, name)
        if not s:
            L.append(f"| {name} | {note} | {', '.join(map(str, paper))}° | not run | | | | | | |")
            continue
        v = s[key]
        diff, ok = band(v, paper, tol)
        L.append(f"| {name} | {note} | {', '.join(map(str, paper))}° | {v:.2f}° | "
                 f"{diff:.2f}° | {'yes' if ok else 'NO'} (±{tol}°) | {s['initial_particles']} | "
                 f"{s['initial_void_ratio']:.4f} | {s['wall_seconds'] / 60:.1f} min | "
                 f"{s['threads']} |")
    L += ["", "Other runs (trends, Fig. 5):", "",
          "| scene | phi'peak (no correction) | phi'peak (area corrected) | at axial strain | "
          "envelope: no correction / corrected | platen imbalance | spheres | run time |",
          "|---|---|---|---|---|---|---|---|"]
    others = ["fbb-0.178", "fbb-0.268", "fbd-0", "fbd-0.05", "fbd-0.1", "fbd-0.3",
              "mono-periodic-dense", "mono-periodic-3000kpa", "mono-periodic-dense-3000kpa",
              "poly-periodic-dense-3000kpa",
              "mono-periodic-10k", "mono-cylinder",
              "mono-periodic-band", "poly-periodic-band"]
    # Written by make_scenes.py but not run by default (run_triaxial.sh): listed when run.
    optional = ["mono-cylinder-band", "walls-fbd0-band", "walls-fbd0.096-band",
                "walls-fbd0.228-band"] + FRICTION_WALLS
    for name in ["mono-periodic", "poly-periodic"] + others + optional:
        s = load(a.runs, name)
        if not s and name in optional:
            continue
        if s:
            e0, e1 = envelope_peaks(s)
            L.append(f"| {name} | {s['phi_peak_deg']:.2f}° | {s['phi_peak_area_corrected_deg']:.2f}° "
                     f"| {100 * s['phi_peak_axial_strain']:.1f}% | {e0:.2f}° / {e1:.2f}° | "
                     f"{100 * s['platen_force_imbalance_max']:.1f}% | {s['initial_particles']} | "
                     f"{s['wall_seconds'] / 60:.1f} min |")
        else:
            L.append(f"| {name} | not run | | | | | | |")
    L += ["", "Quasi-static check (platen imbalance): largest |F_top - F_bottom + F_side_z| / "
          "mean platen force beyond 0.5% axial strain, the forces averaged over each macro.csv "
          "interval (target 2%); F_side_z, the radial walls' vertical force, is zero with "
          "periodic boundaries.", "",
          "Table 1 (void ratio e and coordination number N against axial strain):", "",
          "| axial strain | paper mono e | ours | paper mono N | ours | paper poly e | ours | "
          "paper poly N | ours |", "|---|---|---|---|---|---|---|---|---|"]
    mono, poly = load(a.runs, "mono-periodic"), load(a.runs, "poly-periodic")
    for eps, (me, mn, pe, pn) in TABLE1.items():
        row = [f"{eps}%"]
        for s, e, n in ((mono, me, mn), (poly, pe, pn)):
            if s:
                row += [f"{e}", f"{at_strain(s, eps, 'void_ratio'):.3f}", f"{n}",
                        f"{at_strain(s, eps, 'coordination'):.2f}"]
            else:
                row += [f"{e}", "–", f"{n}", "–"]
        L.append("| " + " | ".join(row) + " |")

    from importlib import util
    spec = util.spec_from_file_location(
        "plot_macro", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                   "plot_macro.py"))
    L.append("")
    for name, paper, f in (("mono-periodic", "mono", "triaxial_fig4a_mono.png"),
                           ("poly-periodic", "poly", "triaxial_fig4b_poly.png")):
        s = load(a.runs, name)
        if s:
            os.system(f"/usr/bin/python3 {spec.origin} {s['dir']} --paper {paper} "
                      f"--out {fig(f)} --label {name} > /dev/null")
            L.append(f"![{name}]({rel(fig(f))})")
    figure_sweep(a.runs, ["mono-periodic", "fbb-0.178", "fbb-0.268"],
                 ["fbb 0.096", "fbb 0.178", "fbb 0.268"], "stress_ratio",
                 "Fig. 5(a): inter-sphere friction (fbd 0.228)", fig("triaxial_fig5a_fbb.png"))
    figure_sweep(a.runs, ["fbd-0", "fbd-0.05", "fbd-0.1", "mono-periodic", "fbd-0.3"],
                 ["fbd 0", "fbd 0.05", "fbd 0.1", "fbd 0.228", "fbd 0.3"], "stress_ratio",
                 "Fig. 5(b): sphere-platen friction (fbb 0.096)", fig("triaxial_fig5b_fbd.png"))
    figure_sweep(a.runs, ["walls-fbd0", "walls-fbd0.096", "mono-periodic", "walls-fbd0.228"],
                 ["rigid walls, fbd 0", "rigid walls, fbd 0.096", "periodic",
                  "rigid walls, fbd 0.228"], "stress_ratio_area_corrected",
                 "Fig. 7: circumferential boundaries (area corrected)",
                 fig("triaxial_fig7_walls.png"),
                 paper_lines=FIG7_PAPER)
    figures = ["triaxial_fig5a_fbb.png", "triaxial_fig5b_fbd.png", "triaxial_fig7_walls.png"]
    # The two readings of the paper's protocol side by side (docs/validation.md, stop 24).
    readings = ["mono-periodic", "mono-periodic-dense-3000kpa", "poly-periodic",
                "poly-periodic-dense-3000kpa"]
    if all(load(a.runs, n) for n in readings):
        labels = ["mono, e0 0.615, 80 kPa", "mono, dense, 3000 kPa", "poly, e0 0.604, 80 kPa",
                  "poly, dense, 3000 kPa"]
        figure_sweep(a.runs, readings, labels, "stress_ratio",
                     "Fig. 4, two readings of the protocol (no area correction)",
                     fig("triaxial_fig4_readings.png"),
                     paper_lines=[(19.2, "paper mono 19.2°"), (20.0, "paper poly 20.0°")])
        figure_sweep(a.runs, readings, labels, "stress_ratio_area_corrected",
                     "Fig. 4, two readings of the protocol (area corrected)",
                     fig("triaxial_fig4_readings_corrected.png"),
                     paper_lines=[(17.4, "paper mono 17.4°"),
                                  (16.1, "paper mono 16.1°, poly 15.9–16.2°")],
                     first_right=True)
        figures += ["triaxial_fig4_readings.png", "triaxial_fig4_readings_corrected.png"]
    if any(load(a.runs, n) for n in FRICTION_WALLS):
        figure_sweep(a.runs, [FRICTION_WALLS[0], FRICTION_WALLS[1], "mono-periodic",
                              FRICTION_WALLS[2]],
                     ["rigid walls, fbd 0", "rigid walls, fbd 0.096", "periodic",
                      "rigid walls, fbd 0.228"], "stress_ratio_area_corrected",
                     "Fig. 7, the walls' specimen expanded at the periodic one's friction",
                     fig("triaxial_fig7_walls_friction.png"),
                     paper_lines=FIG7_PAPER)
        figures.append("triaxial_fig7_walls_friction.png")
    figure_shapes(a.runs, ["fbd-0", "fbd-0.05", "fbd-0.1", "mono-periodic", "fbd-0.3"],
                  ["fbd 0", "fbd 0.05", "fbd 0.1", "fbd 0.228", "fbd 0.3"],
                  "Fig. 6: deformed shape against fbd", fig("triaxial_fig6_shapes.png"))
    figure_shapes(a.runs, ["walls-fbd0", "walls-fbd0.096", "walls-fbd0.228", "mono-periodic"],
                  ["rigid walls, fbd 0", "rigid walls, fbd 0.096", "rigid walls, fbd 0.228",
                   "periodic"], "Fig. 8: deformed shape, rigid walls",
                  fig("triaxial_fig8_shapes.png"))
    for f in figures + ["triaxial_fig6_shapes.png", "triaxial_fig8_shapes.png"]:
        L.append(f"![{f}]({rel(fig(f))})")
    L += ["", END]
    text = open(a.doc).read() if os.path.exists(a.doc) else ""
    block = "\n".join(L)
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(a.doc, "w") as f:
        f.write(text)
    print(a.doc)


if __name__ == "__main__":
    main()
