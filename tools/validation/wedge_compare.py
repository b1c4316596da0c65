#!/usr/bin/python3
"""Compares a quadrant run with circumferential periodic boundaries against the full-cylinder
run of the same packing (scenes/examples/wedge-quadrant.toml, wedge-full.toml): energies,
contacts and base force (quadrant x 4 against full), and the sphere positions frame by frame.
Writes docs/figures/wedge_vs_full.png and the table block of docs/validation.md.

usage: wedge_compare.py QUADRANT_RUN_DIR FULL_RUN_DIR [--update-doc]"""
import csv
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "python"))
import demdump  # noqa: E402


def series(run):
    with open(os.path.join(run, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def position_error(qrun, frun):
    """Largest distance between each quadrant sphere and the full-cylinder copy in its place."""
    out = []
    for fq, ff in zip(demdump.open_dump(os.path.join(qrun, "dump.bin")),
                      demdump.open_dump(os.path.join(frun, "dump.bin"))):
        n = len(fq.id)
        full = {int(i): (x, y, z) for i, x, y, z in zip(ff.id, ff.x, ff.y, ff.z)}
        worst = 0.0
        for i, x, y, z in zip(fq.id, fq.x, fq.y, fq.z):
            d = min(np.linalg.norm(np.subtract((x, y, z), full[int(i) + k * n])) for k in range(4))
            worst = max(worst, d)
        out.append((int(fq.step), float(fq.time), worst))
    return out


def main():
    qrun, frun = sys.argv[1], sys.argv[2]
    q, f = series(qrun), series(frun)
    t = q["time_s"]
    err = position_error(qrun, frun)

    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    ax[0].plot(t, 4 * q["kinetic_translational_J"], label="quadrant x 4 (periodic)")
    ax[0].plot(f["time_s"], f["kinetic_translational_J"], "--", label="full cylinder")
    ax[0].set(xlabel="time [s]", ylabel="translational kinetic energy [J]")
    ax[1].plot(t, 4 * q["contacts"], label="quadrant x 4")
    ax[1].plot(f["time_s"], f["contacts"], "--", label="full cylinder")
    ax[1].set(xlabel="time [s]", ylabel="sphere-sphere contacts")
    ax[2].semilogy([e[1] for e in err], [max(e[2], 1e-17) for e in err], "o-")
    ax[2].set(xlabel="time [s]", ylabel="largest position difference [m]")
    for a in ax[:2]:
        a.legend(frameon=False)
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle("Column collapse: quadrant with circumferential periodic boundaries against the full cylinder")
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "figures", "wedge_vs_full.png")
    fig.savefig(out, dpi=130)

    lines = ["| step | time [s] | KE quadrant x 4 [J] | KE full [J] | contacts quadrant x 4 | contacts full | base F_z quadrant x 4 [N] | base F_z full [N] | largest position difference [m] |",
             "|---|---|---|---|---|---|---|---|---|"]
    errs = {e[0]: e[2] for e in err}
    for k in range(len(t)):
        step = int(q["step"][k])
        if step not in errs:
            continue
        lines.append(f"| {step} | {t[k]:.4f} | {4 * q['kinetic_translational_J'][k]:.6e} | "
                     f"{f['kinetic_translational_J'][k]:.6e} | {4 * q['contacts'][k]:.0f} | "
                     f"{f['contacts'][k]:.0f} | {4 * q['base_fz_N'][k]:.5f} | {f['base_fz_N'][k]:.5f} | "
                     f"{errs[step]:.2e} |")
    table = "\n".join(lines)
    print(table)
    print("figure:", out)
    if "--update-doc" in sys.argv:
        doc = os.path.join(ROOT, "docs", "validation.md")
        text = open(doc).read()
        new = re.sub(r"(<!-- wedge:table begin -->\n).*?(<!-- wedge:table end -->)",
                     lambda m: m.group(1) + table + "\n" + m.group(2), text, flags=re.S)
        open(doc, "w").write(new)


if __name__ == "__main__":
    main()
