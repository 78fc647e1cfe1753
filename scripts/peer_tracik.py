#!/usr/bin/env python3
"""antik's Python package beside TRAC-IK's Python bindings (pytracik, from PyPI) on
the same URDF and the same poses, one thread each, scored alike (1e-5 robot units,
1e-4 rad, inside the limits, checked with antik's FK).

Usage: RAYON_NUM_THREADS=1 scripts/peer_tracik.py [N] [TIMEOUT_S]
"""
import sys
import time

import numpy as np
import pytracik

import antik

N = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
TIMEOUT = float(sys.argv[2]) if len(sys.argv) > 2 else 0.005
URDF = "data/robots/puma560.urdf"

robot = antik.Robot.from_urdf(URDF, "link0", "tool")
lim = robot.limits
rng = np.random.default_rng(11)
T = robot.fk(lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((N, robot.n)))


def score(q):
    ok = np.isfinite(q).all(axis=1) & ((q >= lim[:, 0]) & (q <= lim[:, 1])).all(axis=1)
    qq = np.where(np.isfinite(q), q, 0.0)
    A = robot.fk(qq)
    pos = np.linalg.norm(A[:, :3, 3] - T[:, :3, 3], axis=1)
    r = A[:, :3, :3].swapaxes(1, 2) @ T[:, :3, :3]
    w = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    rot = np.arctan2(0.5 * np.linalg.norm(w, axis=1), 0.5 * (np.trace(r, axis1=1, axis2=2) - 1))
    return (ok & (pos <= 1e-5) & (rot <= 1e-4)).mean()


urdf = open(URDF).read()
ik = pytracik.TRAC_IK("link0", "tool", urdf, TIMEOUT, 1e-5, pytracik.Speed)
seed = (lim[:, 0] + lim[:, 1]) / 2
quats = []
for t in T:
    m = t[:3, :3]
    w = np.sqrt(max(0.0, 1 + np.trace(m))) / 2
    quats.append([(m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w), (m[1, 0] - m[0, 1]) / (4 * w), w])
t0 = time.perf_counter()
qt = []
for t, (qx, qy, qz, qw) in zip(T, quats):
    # pytracik returns [status, q1..qn]; status > 0 when TRAC-IK found a solution.
    r = pytracik.ik(ik, seed, t[0, 3], t[1, 3], t[2, 3], qx, qy, qz, qw)
    qt.append(r[1:] if r[0] > 0 else np.full(robot.n, np.nan))
tt = time.perf_counter() - t0
qt = np.array(qt)
solver = antik.Solver(robot, backend="cpu")
t0 = time.perf_counter()
res = solver.solve(T)
ta = time.perf_counter() - t0
print(f"| TRAC-IK (pytracik, Speed, {TIMEOUT * 1e3:g} ms) | {100 * score(qt):.2f} % | {N / tt:.0f} |")
print(f"| antik (Python, 1 solve call) | {100 * score(res.q[:, 0]):.2f} % | {N / ta:.0f} |")
