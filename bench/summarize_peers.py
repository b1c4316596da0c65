#!/usr/bin/python3
"""Table of bench/compare_peers.sh: median loop time per configuration and size, particle-
steps per second, contacts per sphere and mean stress at the end, and the ratio of ours to
each peer. usage: summarize_peers.py LOGDIR"""
import glob
import json
import os
import re
import statistics
import sys


def parse(path):
    """(loop seconds, steps, N, contacts per sphere, p [MPa]) of one run, or None."""
    base = path[:-4]
    if os.path.basename(base).startswith("ours"):
        summary = os.path.join(base + ".run", "summary.json")
        if not os.path.exists(summary):
            return None
        s = json.load(open(summary))
        return s["wall_seconds"], s["steps"], s["particles"], s["contacts_per_particle"], s["mean_stress_pa"] / 1e6
    text = open(path, errors="replace").read()
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", text)
    res = re.search(r"RESULT Zpp ([0-9.eE+-]+) pmean ([0-9.eE+-]+)", text)
    if not loops or not res:
        return None
    t, steps, n = loops[0]
    return float(t), int(steps), int(n), float(res.group(1)), float(res.group(2)) / 1e6


def main():
    logdir = sys.argv[1]
    runs = {}
    for path in sorted(glob.glob(os.path.join(logdir, "*_N*_r*.log"))):
        m = re.match(r"(.+)_N(\d+)_r\d+\.log", os.path.basename(path))
        r = parse(path)
        if m and r:
            runs.setdefault((m.group(1), int(m.group(2))), []).append(r)
    print("| code | N | steps | runs | loop time median (min–max) [s] | particle-steps/s | "
          "contacts/sphere | p [MPa] | ours (same threads) / this |")
    print("|---|---|---|---|---|---|---|---|---|")
    rate = {}
    for (cfg, n), rs in runs.items():
        t = statistics.median(r[0] for r in rs)
        rate[(cfg, n)] = rs[0][1] * rs[0][2] / t
    for (cfg, n), rs in sorted(runs.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        ts = [r[0] for r in rs]
        t = statistics.median(ts)
        par = cfg[-1]
        ours = rate.get((f"ours_t{par}", n))
        ratio = f"{ours / rate[(cfg, n)]:.2f}" if ours else "–"
        print(f"| {cfg} | {n} | {rs[0][1]} | {len(rs)} | {t:.2f} ({min(ts):.2f}–{max(ts):.2f}) | "
              f"{rate[(cfg, n)]:.3e} | {rs[-1][3]:.4f} | {rs[-1][4]:.4f} | {ratio} |")


if __name__ == "__main__":
    main()
