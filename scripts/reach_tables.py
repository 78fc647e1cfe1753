#!/usr/bin/env python3
"""The reachability-map tables of docs/BENCHMARKS.md (2 threads):
1. a 5 cm Panda map over its whole reach with 50 orientations (`antik reach`
   defaults): wall time, queries rejected early, solved, reached; and `--check`:
   reached queries confirmed by FK, boundary misses a dense multistart solves,
   rejected queries it solves;
2. at 10 cm, neighbour seeding on and off and random multistart (`--starts random`),
   queries/s and the boundary misses;
3. `antik solve` on the same 10 cm queries written as a pose file, at the same
   iteration budget.
Map times are medians of 3 runs (the checks are deterministic and run once).
Prints Markdown. Usage: scripts/reach_tables.py   (ANTIK=target/release/antik;
SKIP_MAP=1 leaves out the 5 cm map)"""
import os
import re
import statistics
import subprocess
import tempfile
import time

import numpy as np

ANTIK = os.environ.get("ANTIK", "target/release/antik")
tmp = tempfile.mkdtemp()


def reach(*args):
    t0 = time.time()
    p = subprocess.run([ANTIK, "reach", "--robot", "panda", "--out", os.path.join(tmp, "m.npz"), *args],
                       capture_output=True, text=True, check=True)
    wall = time.time() - t0
    s = re.search(r"= (\d+) queries: (\d+) rejected early, (\d+) solved \((\d+) seeded by a neighbour\), "
                  r"(\d+) reached .*; ([\d.]+) s, (\d+) queries/s", p.stderr)
    # The check's lines by what they check (without kept solutions the reached
    # queries are not checked, and that line has no count).
    checks = {}
    for line in p.stdout.splitlines():
        k = re.search(r"(\d+)/(\d+)", line)
        for what in ("reached", "boundary", "rejected"):
            if k and line.startswith(what if what != "boundary" else "unreached in boundary"):
                checks[what] = k.groups()
    return s, wall, checks


def timed(*args):
    """The run with --check, and the median map time of it and two more runs."""
    s, wall, checks = reach(*args, "--check", "2000")
    times = [float(s[6])] + [float(reach(*args)[0][6]) for _ in range(2)]
    return s, statistics.median(times), checks


def whole_map():
    """The 5 cm map: its counts, the median map time of 3 runs, the checks."""
    s, t, checks = timed("--resolution", "0.05", "--keep-solutions")
    print("## A 5 cm Panda map, 50 orientations\n")
    print("| queries | rejected early | solved | seeded by a neighbour | reached | map time (median of 3) | "
          "reached confirmed by FK | boundary misses solved by 200 LM starts | rejected solved by 200 LM starts |")
    print("|---|---|---|---|---|---|---|---|---|")
    (c1, n1), (c2, n2), (c3, n3) = checks["reached"], checks["boundary"], checks["rejected"]
    print(f"| {s[1]} | {s[2]} | {s[3]} | {s[4]} | {s[5]} | {t:.1f} s | {c1}/{n1} | {c2}/{n2} "
          f"({100 * int(c2) / max(1, int(n2)):.2f} %) | {c3}/{n3} |")


if os.environ.get("SKIP_MAP") != "1":
    whole_map()

print("\n## Neighbour seeding, independent voxels and random multistart (10 cm, 50 orientations)\n")
print("| mode | queries/s | map time | seeded | reached | boundary misses solved by 200 LM starts |")
print("|---|---|---|---|---|---|")
for name, extra in [("colony, seeded by neighbours (default)", []),
                    ("colony, independent voxels (`--no-neighbours`)", ["--no-neighbours"]),
                    ("random multistart, seeded by neighbours (`--starts random`)", ["--starts", "random"]),
                    ("random multistart, independent voxels", ["--starts", "random", "--no-neighbours"])]:
    s, t, checks = timed("--resolution", "0.1", *extra)
    c, n = checks["boundary"]
    print(f"| {name} | {int(s[1]) / t:.0f} | {t:.1f} s | {s[4]} | {s[5]} | {c}/{n} ({100 * int(c) / max(1, int(n)):.2f} %) |")

print("\n## `antik reach` against `antik solve` on the same queries (10 cm, 50 orientations)\n")
m = np.load(os.path.join(tmp, "m.npz"))
c, o = m["centers"], m["orientations"]
V, O = len(c), len(o)
rows = np.concatenate([np.repeat(c, O, axis=0), np.tile(o, (V, 1))], axis=1)
poses = os.path.join(tmp, "q.csv")
with open(poses, "w") as f:
    f.write("id,row,x,y,z,qw,qx,qy,qz\n")
    for i, r in enumerate(rows):
        f.write(f"{i},{i}," + ",".join(repr(float(v)) for v in r) + "\n")
t_reach = statistics.median(float(reach("--resolution", "0.1")[0][6]) for _ in range(3))
s = reach("--resolution", "0.1")[0]
t0 = time.time()
p = subprocess.run([ANTIK, "solve", "--robot", "panda", "--poses", poses, "--out", os.path.join(tmp, "s.csv"),
                    "--max-iter", "6", "--backend", "cpu", "--quiet"], capture_output=True, text=True, check=True)
solve_wall = time.time() - t0
conv = 0
with open(os.path.join(tmp, "s.csv")) as f:
    head = f.readline().strip().split(",")
    k = head.index("converged")
    conv = sum(1 for l in f if l.strip().split(",")[k] == "true")
print("| command | queries | reached | time | ratio |")
print("|---|---|---|---|---|")
print(f"| `antik reach --resolution 0.1` | {s[1]} | {s[5]} | {t_reach:.1f} s | 1 |")
print(f"| `antik solve --max-iter 6` on the same queries | {V * O} | {conv} | {solve_wall:.1f} s | "
      f"{solve_wall / t_reach:.2f}× the map's time |")
