#!/usr/bin/python3
"""Locality of the neighbour pairs along a space-filling curve (the performance issue, target 3).

Orders a packing's spheres along the Z-order curve the engine uses (Morton over the cells of
size 2 r_max + skin, engine/src/neighbour.cpp), along a Hilbert curve over the same cells
(Skilling 2004), and in columns: the cells' shortest axis fastest, the columns along a 2D
Morton or Hilbert curve over the two longer axes. Prints, for the pairs within
r_i + r_j + skin, the share whose two spheres are at least 64, 256, 1,024, 2,048 (the pair
loop's far-j prefetch threshold, kernels.cpp), 8,192 and 65,536 places apart. Far pairs
read kinematics and forces that are no longer in the caches.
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


def spread2(v):  # the low 16 bits of v, one zero bit between each
    v = v & 0xffff
    v = (v | (v << 8)) & 0x00ff00ff
    v = (v | (v << 4)) & 0x0f0f0f0f
    v = (v | (v << 2)) & 0x33333333
    return (v | (v << 1)) & 0x55555555


def hilbert2(u, v, bits=16):
    """Hilbert index of integer coordinates (u, v) on a 2^bits square (the classic xy2d)."""
    u, v, d, s = u.copy(), v.copy(), np.zeros_like(u), 1 << (bits - 1)
    while s > 0:
        ru, rv = (u & s) > 0, (v & s) > 0
        d += s * s * ((3 * ru.astype(np.int64)) ^ rv.astype(np.int64))
        flip = ~rv & ru
        u, v = np.where(flip, s - 1 - u, u), np.where(flip, s - 1 - v, v)
        u, v = np.where(~rv, v, u), np.where(~rv, u, v)
        s >>= 1
    return d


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
    ext = c.max(0) + 1
    a = np.argsort(ext, kind="stable")  # the shortest axis first
    col_morton = (spread2(c[:, a[1]]) | (spread2(c[:, a[2]]) << 1)) * ext[a[0]] + c[:, a[0]]
    col_hilbert = hilbert2(c[:, a[1]], c[:, a[2]]) * ext[a[0]] + c[:, a[0]]
    gaps = (64, 256, 1024, 2048, 8192, 65536)
    print(f"{len(x)} spheres, {len(pairs)} pairs, cells {ext[0]} x {ext[1]} x {ext[2]}")
    print("| order | " + " | ".join(f">= {g:,} apart" for g in gaps) + " | median |")
    print("|---" * (len(gaps) + 2) + "|")
    for name, key in (("Z-order (the engine's)", morton), ("Hilbert", hilbert(c)),
                      ("columns, 2D Z-order", col_morton), ("columns, 2D Hilbert", col_hilbert)):
        order = np.lexsort((np.arange(len(x)), key))  # ties in sphere order, as std::sort of pairs
        rank = np.empty(len(x), np.int64)
        rank[order] = np.arange(len(x))
        gap = np.abs(rank[pairs[:, 0]] - rank[pairs[:, 1]])
        cells = " | ".join(f"{100 * np.mean(gap >= t):.2f}%" for t in gaps)
        print(f"| {name} | {cells} | {int(np.median(gap))} |")


if __name__ == "__main__":
    main()
