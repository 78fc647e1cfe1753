#!/usr/bin/env python3
"""The preference as a secondary term of the colony's F (`--prefer-in-f`): the
chosen solutions' margin and manipulability with it off and on, through
`antik solve`, on 500 random reachable poses of the Panda and the LWR 4, one thread.
Needs the antik Python package (for FK) and a release build.

Usage: RAYON_NUM_THREADS=1 scripts/prefer_in_f.py [POOL]   (ANTIK=target/release/antik)
"""
import csv
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import antik  # noqa: E402
from prefer import manipulability, margin  # noqa: E402

ANTIK = os.environ.get("ANTIK", "target/release/antik")
POOL = sys.argv[1] if len(sys.argv) > 1 else "8"
tmp = tempfile.mkdtemp()
poses, out = os.path.join(tmp, "p.csv"), os.path.join(tmp, "s.csv")
print(f"| robot | prefer | --prefer-in-f | success | margin p10 / p50 | manipulability p10 / p50 | poses/s |")
print("|---|---|---|---|---|---|---|")
for name in ["panda", "lwr4"]:
    robot = antik.Robot.builtin(name)
    lim = robot.limits
    rng = np.random.default_rng(11)
    T = robot.fk(lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((500, robot.n)))
    with open(poses, "w") as f:
        f.write("id," + ",".join(f"m{i}{j}" for i in range(3) for j in range(4)) + "\n")
        for i, t in enumerate(T):
            f.write(f"{i}," + ",".join(repr(float(v)) for v in t[:3].reshape(-1)) + "\n")
    for prefer in ["margin", "manipulability"]:
        for on in ["false", "true"]:
            t0 = time.perf_counter()
            subprocess.run([ANTIK, "solve", "--robot", name, "--poses", poses, "--out", out,
                            "--prefer", prefer, "--prefer-in-f", on, "--pool", POOL, "--quiet",
                            "--backend", "cpu"], check=True)
            dt = time.perf_counter() - t0
            rows = list(csv.DictReader(open(out)))
            sol = np.array([[float(r[f"q{k + 1}"]) for k in range(robot.n)] for r in rows])
            m = margin(sol, lim)
            w = np.array([manipulability(robot, x) for x in sol])
            conv = np.mean([r["converged"] == "true" for r in rows])
            print(f"| {name} | {prefer} | {on} | {100 * conv:.1f} % | {np.percentile(m, 10):.3f} / "
                  f"{np.median(m):.3f} | {np.percentile(w, 10):.4f} / {np.median(w):.4f} | {500 / dt:.0f} |")
