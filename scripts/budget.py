#!/usr/bin/env python3
"""Preference searches through `antik solve`, one thread, 500 random reachable poses
of the Panda and the LWR 4: the chosen solutions' margin and manipulability.

    scripts/budget.py                   --budget-ms 0.5, 2, 5 against the default pool
                                        of 8, then unreachable PUMA 560 targets with
                                        and without a budget
    scripts/budget.py prefer-in-f POOL  --prefer-in-f false / true at --pool POOL

Needs the antik Python package (for FK) and a release build.
Usage: RAYON_NUM_THREADS=1 scripts/budget.py [prefer-in-f POOL]   (ANTIK=target/release/antik)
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


def preferences(column, variants):
    """One row per robot, preference and variant (label, extra arguments)."""
    print(f"| robot | prefer | {column} | success | margin p10 / p50 | manipulability p10 / p50 | poses/s |")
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
            for label, extra in variants:
                rows, dt = solve(name, ["--prefer", prefer, *extra])
                sol = np.array([[float(r[f"q{k + 1}"]) for k in range(robot.n)] for r in rows])
                m = margin(sol, lim)
                w = np.array([manipulability(robot, x) for x in sol])
                conv = np.mean([r["converged"] == "true" for r in rows])
                print(f"| {name} | {prefer} | {label} | {100 * conv:.1f} % | {np.percentile(m, 10):.3f} / "
                      f"{np.median(m):.3f} | {np.percentile(w, 10):.4f} / {np.median(w):.4f} | {500 / dt:.0f} |")


def unreachable():
    print()
    print("| PUMA 560, 500 unreachable targets | budget | poses/s | median best error |")
    print("|---|---|---|---|")
    subprocess.run([ANTIK, "sample", "--robot", "puma560", "--poses", "500", "--seed", "14",
                    "--unreachable", "--out", poses], check=True)
    for budget in [None, "1", "0.2"]:
        rows, dt = solve("puma560", ["--budget-ms", budget] if budget else [])
        e = np.median([(float(r["pos_err"]) ** 2 + float(r["rot_err"]) ** 2) ** 0.5 for r in rows])
        print(f"| | {budget + ' ms' if budget else 'none (64 iterations)'} | {500 / dt:.0f} | {e:.6f} |")


if __name__ == "__main__":
    if sys.argv[1:2] == ["prefer-in-f"]:
        pool = sys.argv[2] if len(sys.argv) > 2 else "8"
        preferences("--prefer-in-f", [(on, ["--prefer-in-f", on, "--pool", pool]) for on in ["false", "true"]])
    else:
        preferences("budget", [("none (pool of 8)", [])] +
                    [(f"{b} ms", ["--budget-ms", b]) for b in ["0.5", "2", "5"]])
        unreachable()
