#!/usr/bin/python3
"""Writes the packings of wedge-quadrant.toml and wedge-full.toml: a loose column of spheres
(r = 2.0 .. 3.0 mm) placed by random sequential addition in the quadrant 0 <= phi < 90 deg,
rho < 30 mm, 0 < z < 90 mm, without overlaps with each other or with their periodic images;
and the full cylinder made of the four rotated copies (ids q + k N). Deterministic (seeded)."""
import math
import random

random.seed(2026)
R, H, N = 0.030, 0.090, 600
spheres = []


def images(x, y):
    return [(x, y), (-y, x), (-x, -y), (y, -x)]


def fits(x, y, z, r):
    # Not even with its own images: a sphere near the axis would overlap its copies.
    for (u, v) in images(x, y)[1:]:
        if (x - u) ** 2 + (y - v) ** 2 < (2 * r) ** 2:
            return False
    for (a, b, c, s) in spheres:
        for (u, v) in images(a, b):
            if (x - u) ** 2 + (y - v) ** 2 + (z - c) ** 2 < (r + s) ** 2:
                return False
    return True


tries = 0
while len(spheres) < N and tries < 2_000_000:
    tries += 1
    r = random.uniform(0.002, 0.003)
    rho = (R - r) * math.sqrt(random.random())
    phi = 0.5 * math.pi * random.random()
    x, y, z = rho * math.cos(phi), rho * math.sin(phi), random.uniform(r, H - r)
    if fits(x, y, z, r):
        spheres.append((x, y, z, r))

with open("wedge_column_quadrant.xyzr", "w") as f:
    f.write(f"# {len(spheres)} spheres in the quadrant (scenes/examples/make_wedge_column.py)\n")
    for (x, y, z, r) in spheres:
        f.write(f"{x:.17g} {y:.17g} {z:.17g} {r:.17g}\n")
with open("wedge_column_full.xyzr", "w") as f:
    f.write(f"# {4 * len(spheres)} spheres: the four copies of the quadrant, copy k rotated by k*90 deg\n")
    for k in range(4):
        for (x, y, z, r) in spheres:
            u, v = images(x, y)[k]
            f.write(f"{u:.17g} {v:.17g} {z:.17g} {r:.17g}\n")
print(len(spheres), "spheres per quadrant")
