#!/usr/bin/python3
"""The size boxes of the performance issue's target 3: the 4k peer packing as it is, the 16k
one as it is, or copies of the 16k one side by side (2 x 2 for 64k, 4 x 4 for 256k, 8 x 8 for
1,024k), every other copy mirrored, in a box of six steel walls whose top moves down at
0.01 m/s: the physics of the peer scene (../shared/bench/peers.md) at every size.

Writes, in WORK:
  packing_N.xyzr, scene_N.toml (this engine's scene, STEPS steps);
  with --peers also packing_N.data (the LAMMPS/LIGGGHTS data file of the same spheres and box)
  and packing_N_top.stl (LIGGGHTS' moving top wall), for bench/compare_peers.sh.
Prints the scene's path.
  usage: size_box.py N WORK STEPS [--peers]
"""
import argparse
import os
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACK = os.path.join(ROOT, "..", "shared", "bench", "packings")
L16 = 0.11913143646209154  # the 16k packing's cube side (packing_N16000.json, box_m)
COPIES = {16000: 1, 64000: 2, 256000: 4, 1024000: 8}  # copies along x and along y


def box_4k():
    """The 4k packing's cube side, as the peer scene states it (its x_high wall)."""
    path = os.path.join(ROOT, "scenes", "bench", "peer-4k.toml")
    with open(path, "rb") as f:
        walls = tomllib.load(f)["wall"]
    return next(w["point"][0] for w in walls if w["name"] == "x_high")


def mirror(u, c, side):
    """Copy c of a coordinate: mirrored in odd copies, so that each seam is a wall layer facing
    its own mirror image (spheres that touched the wall now touch their images; translated
    copies would put two unrelated wall layers face to face, which overlap and unjam)."""
    return c * side + u if c % 2 == 0 else (c + 1) * side - u


def spheres(n):
    """(rows of x y z r as the packing file spells them, box side, copies along x and y)."""
    if n == 4000:
        src, side, copies = os.path.join(PACK, "packing_N4000.xyzr"), box_4k(), 1
    elif n in COPIES:
        src, side, copies = os.path.join(PACK, "packing_N16000.xyzr"), L16, COPIES[n]
    else:
        sys.exit(f"size {n}: not one of 4000 {' '.join(map(str, COPIES))}")
    with open(src) as f:
        rows = [l.split() for l in f if l.strip() and not l.startswith("#")]
    out = []
    for i in range(copies):
        for j in range(copies):
            for x, y, z, r in rows:
                out.append((mirror(float(x), i, side), mirror(float(y), j, side), float(z), r))
    return out, side, copies


WALLS = [  # name, point (in box sides), normal
    ("x_low", (0, 0, 0), (1.0, 0.0, 0.0)),
    ("x_high", (1, 0, 0), (-1.0, 0.0, 0.0)),
    ("y_low", (0, 0, 0), (0.0, 1.0, 0.0)),
    ("y_high", (0, 1, 0), (0.0, -1.0, 0.0)),
    ("bottom", (0, 0, 0), (0.0, 0.0, 1.0)),
    ("top", (0, 0, 1), (0.0, 0.0, -1.0)),
]


def scene(n, steps, lx, ly, lz):
    text = f"""[scene]
name = "scaling-{n}"
[simulation]
steps = {steps}
dt = 5.0e-7
skin = 3.75e-4
[[material]]
name = "steel"
youngs_modulus = 2.02e11
poisson_ratio = 0.28
density = 7800.0
[contact]
friction = 0.096
restitution = 0.5
[particles]
file = "packing_{n}.xyzr"
material = "steel"
"""
    for name, (a, b, c), normal in WALLS:
        p = [repr(lx) if a else "0.0", repr(ly) if b else "0.0", repr(lz) if c else "0.0"]
        text += f"""[[wall]]
name = "{name}"
point = [{', '.join(p)}]
normal = [{', '.join(map(repr, normal))}]
material = "steel"
"""
    return text + "velocity = [0.0, 0.0, -0.01]\n"  # the top wall's, the last


def data_file(rows, lx, ly, lz):
    """LAMMPS/LIGGGHTS `atom_style sphere`/`granular` data: id type diameter density x y z."""
    head = [f"size box of {len(rows)} spheres (bench/size_box.py)", "", f"{len(rows)} atoms",
            "1 atom types", "", f"0.0 {lx!r} xlo xhi", f"0.0 {ly!r} ylo yhi",
            f"0.0 {lz!r} zlo zhi", "", "Atoms", ""]
    body = [f"{k + 1} 1 {2.0 * float(r)!r} 7800.0 {x:.12e} {y:.12e} {z:.12e}"
            for k, (x, y, z, r) in enumerate(rows)]
    return "\n".join(head + body) + "\n"


def top_stl(lx, ly, lz):
    """The top face as two triangles, for LIGGGHTS' `fix mesh/surface`."""
    corners = [(0.0, 0.0), (lx, 0.0), (lx, ly), (0.0, ly)]
    out = ["solid top"]
    for tri in ((0, 1, 2), (0, 2, 3)):
        out += ["  facet normal 0 0 1", "    outer loop"]
        out += [f"      vertex {corners[v][0]:.12e} {corners[v][1]:.12e} {lz:.12e}" for v in tri]
        out += ["    endloop", "  endfacet"]
    return "\n".join(out + ["endsolid top"]) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("n", type=int)
    ap.add_argument("work")
    ap.add_argument("steps", type=int)
    ap.add_argument("--peers", action="store_true", help="also the peers' data and STL files")
    a = ap.parse_args()
    rows, side, copies = spheres(a.n)
    lx, ly, lz = side * copies, side * copies, side
    os.makedirs(a.work, exist_ok=True)
    stem = os.path.join(a.work, f"packing_{a.n}")
    with open(stem + ".xyzr", "w") as f:
        f.writelines(f"{x:.12e} {y:.12e} {z:.12e} {r}\n" for x, y, z, r in rows)
    path = os.path.join(a.work, f"scene_{a.n}.toml")
    with open(path, "w") as f:
        f.write(scene(a.n, a.steps, lx, ly, lz))
    if a.peers:
        with open(stem + ".data", "w") as f:
            f.write(data_file(rows, lx, ly, lz))
        with open(stem + "_top.stl", "w") as f:
            f.write(top_stl(lx, ly, lz))
    print(path)


if __name__ == "__main__":
    main()
