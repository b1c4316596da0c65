#!/usr/bin/python3
"""Locality of the neighbour pairs along a space-filling curve (the performance issue, target 3).

Orders a packing's spheres along the Z-order curve the engine uses (Morton over the cells of
size 2 r_max + skin, engine/src/neighbour.cpp) and along a Hilbert curve over the same cells
(Skilling 2004), and prints, for the pairs within r_i + r_j + skin, the share whose two
spheres are at least 100, 1,000, 10,000 and 100,000 places apart. Far pairs read kinematics
and forces that are no longer in the caches.
    /usr/bin/python3 bench/curve_locality.py PACKING.xyzr [SKIN]      (x y z r per line)
Needs Debian's python3-numpy and python3-scipy.
"""
import sys

try:
    import numpy as np
    from scipy.spatial import cKDTree
except ImportError as e:
    sys.exit(f"curve_locality.py: {e}; apt-get install python3-numpy python3-scipy, "
             "and run it with /usr/bin/python3")


def spread(v):  # the low 10 bits of v, two zero bits between each (as spread10)
    v = v & 0x3ff
    v = (v | (v << 16)) & 0x030000ff
    v = (v | (v << 8)) & 0x0300f00f
    v = (v | (v << 4)) & 0x030c30c3
    return (v | (v << 2)) & 0x09249249


def hilbert(c, bits=10):
    """Hilbert index of integer cell coordinates c (n x 3), Skilling's transpose form."""
    X = [c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy()]
    n, M = 3, 1 << (bits - 1)
    Q = M
    while Q > 1:
        P = Q - 1
        for i in range(n):
            m = (X[i] & Q) != 0
            X[0] = np.where(m, X[0] ^ P, X[0])
            t = np.where(m, 0, (X[0] ^ X[i]) & P)
            X[0] ^= t
            X[i] ^= t
        Q >>= 1
    for i in range(1, n):
        X[i] ^= X[i - 1]
    t, Q = np.zeros_like(X[0]), M
    while Q > 1:
        t = np.where((X[n - 1] & Q) != 0, t ^ (Q - 1), t)
        Q >>= 1
    for i in range(n):
        X[i] ^= t
    key = np.zeros_like(X[0])
    for b in range(bits - 1, -1, -1):
        for i in range(n):
            key = (key << 1) | ((X[i] >> b) & 1)
    return key


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = np.loadtxt(sys.argv[1], comments="#", ndmin=2)
    if d.shape[1] != 4:
        sys.exit(f"{sys.argv[1]}: expected 4 columns (x y z r), found {d.shape[1]}")
    skin = float(sys.argv[2]) if len(sys.argv) > 2 else 3.75e-4
    x, r = d[:, :3], d[:, 3]
    cut = 2 * r.max() + skin
    c = np.floor((x - x.min(0)) / cut).astype(np.int64)
    pairs = cKDTree(x).query_pairs(cut, output_type="ndarray")
    dist = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    pairs = pairs[dist < r[pairs[:, 0]] + r[pairs[:, 1]] + skin]
    morton = spread(c[:, 0]) | (spread(c[:, 1]) << 1) | (spread(c[:, 2]) << 2)
    print(f"{len(x)} spheres, {len(pairs)} pairs")
    print("| curve | >= 100 apart | >= 1,000 | >= 10,000 | >= 100,000 | median |")
    print("|---|---|---|---|---|---|")
    for name, key in (("Z-order (the engine's)", morton), ("Hilbert", hilbert(c))):
        order = np.lexsort((np.arange(len(x)), key))  # ties in sphere order, as std::sort of pairs
        rank = np.empty(len(x), np.int64)
        rank[order] = np.arange(len(x))
        gap = np.abs(rank[pairs[:, 0]] - rank[pairs[:, 1]])
        cells = " | ".join(f"{100 * np.mean(gap >= t):.2f}%" for t in (100, 1000, 10000, 100000))
        print(f"| {name} | {cells} | {int(np.median(gap))} |")


if __name__ == "__main__":
    main()
