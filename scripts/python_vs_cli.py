#!/usr/bin/env python3
"""Python against the command line on the same poses: `Solver.solve` on a numpy
array against `antik solve` on the same poses as a CSV file (the whole process,
reading and writing included), PUMA 560, 100 000 random reachable poses from
`antik sample`, CPU backend, 1 and 2 threads, median of 3.
Usage: scripts/python_vs_cli.py [N]   (ANTIK=target/release/antik)"""
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np


ANTIK = os.environ.get("ANTIK", "target/release/antik")
N = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
d = tempfile.mkdtemp()
poses = os.path.join(d, "p.csv")
subprocess.run([ANTIK, "sample", "--robot", "puma560", "--poses", str(N), "--seed", "3", "--out", poses], check=True)
with open(poses) as f:
    quat = np.array([[float(r[c]) for c in ("x", "y", "z", "qw", "qx", "qy", "qz")] for r in csv.DictReader(f)])
print("| threads | Solver.solve (numpy) s | antik solve (CSV to CSV) s | Python / CLI |")
print("|---|---|---|---|")
for threads in ("1", "2"):
    py, cli = [], []
    for _ in range(3):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        np.save(os.path.join(d, "q.npy"), quat)
        code = ("import numpy as np, antik, sys, time; q = np.load(sys.argv[1]); "
                "s = antik.Solver(antik.Robot.builtin('puma560'), backend='cpu'); "
                "t0 = time.perf_counter(); r = s.solve(q); print(time.perf_counter() - t0, r.success.mean())")
        o = subprocess.run([sys.executable, "-c", code, os.path.join(d, "q.npy")], env=env, check=True,
                           capture_output=True, text=True).stdout.split()
        py.append(float(o[0]))
        assert float(o[1]) == 1.0
        t0 = time.perf_counter()
        subprocess.run([ANTIK, "solve", "--robot", "puma560", "--poses", poses, "--out", os.path.join(d, "s.csv"),
                        "--backend", "cpu", "--quiet"], env=env, check=True)
        cli.append(time.perf_counter() - t0)
    a, b = statistics.median(py), statistics.median(cli)
    print(f"| {threads} | {a:.2f} | {b:.2f} | {a / b:.2f} |")
