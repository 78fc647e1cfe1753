#!/usr/bin/env python3
"""`--budget-ms`: the chosen solutions' margin and manipulability (Panda, LWR 4) with
a preference under a time budget per pose against the default pool of 8, and the
time of unreachable PUMA 560 targets with and without a budget; `antik solve`, one
thread, 500 poses. Needs the antik Python package (for FK) and a release build.

Usage: RAYON_NUM_THREADS=1 scripts/budget.py   (ANTIK=target/release/antik)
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
tmp = tempfile.mkdtemp()
poses, out = os.path.join(tmp, "p.csv"), os.path.join(tmp, "s.csv")


def solve(robot, extra):
    t0 = time.perf_counter()
    subprocess.run([ANTIK, "solve", "--robot", robot, "--poses", poses, "--out", out, "--quiet",
                    "--backend", "cpu", *extra], check=True)
    dt = time.perf_counter() - t0
    return list(csv.DictReader(open(out))), dt


print("| robot | prefer | budget | success | margin p10 / p50 | manipulability p10 / p50 | poses/s |")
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
        for budget in [None, "0.5", "2", "5"]:
            extra = ["--prefer", prefer] + (["--budget-ms", budget] if budget else [])
            rows, dt = solve(name, extra)
            sol = np.array([[float(r[f"q{k + 1}"]) for k in range(robot.n)] for r in rows])
            m = margin(sol, lim)
            w = np.array([manipulability(robot, x) for x in sol])
            conv = np.mean([r["converged"] == "true" for r in rows])
            label = f"{budget} ms" if budget else "none (pool of 8)"
            print(f"| {name} | {prefer} | {label} | {100 * conv:.1f} % | {np.percentile(m, 10):.3f} / "
                  f"{np.median(m):.3f} | {np.percentile(w, 10):.4f} / {np.median(w):.4f} | {500 / dt:.0f} |")

print()
print("| PUMA 560, 500 unreachable targets | budget | poses/s | median best error |")
print("|---|---|---|---|")
subprocess.run([ANTIK, "sample", "--robot", "puma560", "--poses", "500", "--seed", "14",
                "--unreachable", "--out", poses], check=True)
for budget in [None, "1", "0.2"]:
    rows, dt = solve("puma560", ["--budget-ms", budget] if budget else [])
    e = np.median([(float(r["pos_err"]) ** 2 + float(r["rot_err"]) ** 2) ** 0.5 for r in rows])
    print(f"| | {budget + ' ms' if budget else 'none (64 iterations)'} | {500 / dt:.0f} | {e:.6f} |")
