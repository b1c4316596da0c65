#!/usr/bin/python3
"""Writes cloud.xyzr: 1,000 spheres (r = 2..3 mm) on a jittered lattice above a box floor,
the start of the demo scene settle.toml. Deterministic (seeded)."""
import random

random.seed(2007)
a = 6.3e-3  # lattice spacing [m]
with open("cloud.xyzr", "w") as f:
    f.write("# x y z r [m]: 10 x 10 x 10 spheres for scenes/demo/settle.toml\n")
    for k in range(10):
        for j in range(10):
            for i in range(10):
                r = random.uniform(2.0e-3, 3.0e-3)
                jit = 0.5 * (a - 2 * r)
                x = (i + 0.5) * a + random.uniform(-jit, jit)
                y = (j + 0.5) * a + random.uniform(-jit, jit)
                z = (k + 0.5) * a + random.uniform(-jit, jit) + 0.01
                f.write(f"{x:.9e} {y:.9e} {z:.9e} {r:.9e}\n")
