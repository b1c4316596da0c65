#!/usr/bin/python3
"""The scorecard of bench/scorecard.sh: the performance issue's targets 1-4 from the outputs
that script keeps in WORK (triaxial/, peers.txt, sizes.txt, efficiency.txt).
    /usr/bin/python3 bench/scorecard.py WORK
"""
import hashlib
import json
import os
import re
import sys


def table_rows(path, ncols):
    """The data rows of the markdown tables in path, as lists of stripped cells."""
    rows = []
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and len(cells) == ncols and not cells[0].startswith("-"):
            rows.append(cells)
    return rows


def peers(work):
    """{(config, N): (particle-steps/s, contacts per sphere, p [MPa])} of compare_peers."""
    out = {}
    for c in table_rows(os.path.join(work, "peers.txt"), 9):
        if c[1].isdigit():
            out[(c[0], int(c[1]))] = (float(c[5]), float(c[6]), float(c[7]))
    return out


def target1(p):
    """Ratios of ours to each peer at the same parallelism, and the physics check."""
    lines, ok, seen = [], True, False
    for n in sorted({n for _, n in p}):
        for par in ("2", "1"):
            ours = p.get((f"ours_t{par}", n))
            if not ours:
                continue
            # The issue asks 1.5x the legacy style at 4,000 spheres only.
            for peer, need in (("liggghts", 2.0), ("lammps-granhh", 1.5 if n == 4000 else 0.0)):
                other = p.get((f"{peer}_np{par}", n))
                if not other:
                    continue
                seen = True
                ratio = ours[0] / other[0]
                ok &= ratio >= need
                dz = abs(ours[1] / other[1] - 1)
                dp = abs(ours[2] / other[2] - 1)
                ok &= dz <= 0.02 and dp <= 0.02
                lines.append(f"{ratio:.2f}x {peer} at {n} ({par} vs {par}; contacts "
                             f"{100 * dz:.2f}% and p {100 * dp:.2f}% apart)")
    return "; ".join(lines) or "no peer ran", ("yes" if ok else "no") if seen else "–"


def round_trip(work):
    """host_check's cache-line round trip between the two vCPUs [ns], or None."""
    path = os.path.join(work, "host.txt")
    if not os.path.exists(path):
        return None
    m = re.search(r"^\| cache line round trip between cpu 0 and cpu 1 \| (\d+) ns \|$",
                  open(path).read(), re.M)
    return int(m.group(1)) if m else None


def target2(work):
    text = open(os.path.join(work, "efficiency.txt")).read()
    m = re.search(r"median of the pairs' efficiencies: (\d+)% \(range (\d+)-(\d+)%\)", text)
    if not m:
        return "no efficiency line in efficiency.txt", "–"
    e = int(m.group(1))
    rt = round_trip(work)
    host = f"; a cache line's round trip between the vCPUs {rt} ns" if rt is not None else ""
    return (f"{e}% (median of the pairs, range {m.group(2)}–{m.group(3)}%){host}",
            "yes" if e >= 90 else "no")


def target3(work):
    ns, mem = {}, []
    for c in table_rows(os.path.join(work, "sizes.txt"), 9):
        if c[0].isdigit():
            ns[(int(c[0]), int(c[1]))] = float(c[5])
            mem.append(float(c[7]))
    parts, ok = [], True
    for t in sorted({t for _, t in ns}):
        base = ns.get((4000, t))
        sizes = sorted(n for n, tt in ns if tt == t)
        if not base:
            continue
        worst = max(ns[(n, t)] / base for n in sizes)
        ok &= worst <= 1.2
        parts.append(f"{t} thread{'s' if t > 1 else ''}: " +
                     " / ".join(f"{ns[(n, t)]:.1f}" for n in sizes) +
                     f" ns for {', '.join(str(n) for n in sizes)} spheres, largest ratio to 4k "
                     f"{worst:.2f}")
    if not parts:
        return "no 4k row in sizes.txt", "–"
    ok_mem = bool(mem) and max(mem) < 1024
    parts.append(f"memory {min(mem):.0f}–{max(mem):.0f} bytes a particle")
    return "; ".join(parts), ("flatness " + ("yes" if ok else "no") +
                              ", memory " + ("yes" if ok_mem else "no"))


def target4(work):
    run = os.path.join(work, "triaxial")
    s = json.load(open(os.path.join(run, "summary.json")))
    wall = s["wall_seconds"]
    boundary = s["timing"].get("membrane", 0.0) + s["timing"].get("periodic wedge", 0.0)
    md5 = hashlib.md5(open(os.path.join(run, "macro.csv"), "rb").read()).hexdigest()[:8]
    share = boundary / wall if wall > 0 else 0.0
    return (f"{wall:.1f} s at {s['threads']} threads; membrane + wedge {100 * share:.1f}%; "
            f"macro.csv md5 {md5}", "yes" if wall < 600 and share < 0.10 else "no")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    work = sys.argv[1]
    print("| target | measured | met? |")
    print("|---|---|---|")
    for name, (text, met) in (
            ("1. 2x LIGGGHTS, 1.5x LAMMPS gran/hertz/history, same physics", target1(peers(work))),
            ("2. 1 -> 2 threads at least 90% efficient (16k)", target2(work)),
            ("3. flat within 20% from 4k; memory under 1 KB", target3(work)),
            ("4. default scene under 10 minutes; membrane + wedge under 10%", target4(work)),
            ("5. accuracy kept", ("the test suite: ctest", "–"))):
        print(f"| {name} | {text} | {met} |")


if __name__ == "__main__":
    main()
