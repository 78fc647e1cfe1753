#!/usr/bin/env python3
"""`antik solve --trajectory` on a circle of the tool, beside TRAC-IK seeded from the
previous solution, with every joint step measured against what the Jacobian
predicts for the path's own step in task space.

The path: 1000 poses on a circle of radius R (default 0.1 m) in the base's xy plane
through the tool position of a start configuration, the orientation held. The start
configuration is the first of a seeded series of random joint vectors in the middle
half of every joint's range whose whole circle antik solves (a start next to a limit
drives a redundant arm's closest-solution tracking into it: with uniform starts the
Panda's paths mostly end in one jump, antik's and TRAC-IK's alike); the path's first row is seeded with it, and TRAC-IK
starts from it too. For step k the prediction is ||pinv(J(q_{k-1})) dx_k||_inf, dx_k
the 6-vector (position difference, rotation vector) between the targets, J the
numeric Jacobian at the solver's previous solution. Reported: success, branch
changes (antik's status; for TRAC-IK a step above --max-step's 0.5 rad), the largest
joint step over the largest prediction, the 99th percentile of the per-step ratio,
poses/s.

With `feasible` instead: 30 paths each for the Panda and the LWR 4 that are feasible
by construction, FK of q0 + a sin(theta) v over two periods (1000 poses, q0 uniform
within the limits, v random with |v|_inf = 1, a <= 0.5 rad and inside the limits),
solved by `antik solve --trajectory` from q0: success, paths with a branch change,
and the largest step over the largest predicted (median, p90, max over the paths).

Usage: RAYON_NUM_THREADS=1 scripts/trajectory.py [N] [R]   (ANTIK=target/release/antik)
       RAYON_NUM_THREADS=1 scripts/trajectory.py feasible
"""
import csv
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytracik

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import antik  # noqa: E402
from peer_tracik_modes import DH, quat, score, urdf_of  # noqa: E402
from prefer import jacobian  # noqa: E402

ANTIK = os.environ.get("ANTIK", "target/release/antik")
FEASIBLE = len(sys.argv) > 1 and sys.argv[1] == "feasible"
N = int(sys.argv[1]) if len(sys.argv) > 1 and not FEASIBLE else 1000
R = float(sys.argv[2]) if len(sys.argv) > 2 else 0.1
DH["ur5"] = ("standard", [(0.089159, 0, np.pi / 2), (0, -0.425, 0), (0, -0.39225, 0),
                          (0.10915, 0, np.pi / 2), (0.09465, 0, -np.pi / 2), (0.0823, 0, 0)], 0.0)


def circle(T0):
    th = np.linspace(0, 2 * np.pi, N, endpoint=False)
    T = np.repeat(T0[None], N, axis=0)
    T[:, 0, 3] += R * (np.cos(th) - 1)
    T[:, 1, 3] += R * np.sin(th)
    return T


def antik_path(name, T, q0, tmp):
    poses, out = os.path.join(tmp, f"{name}.csv"), os.path.join(tmp, f"{name}-out.csv")
    n = len(q0)
    with open(poses, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "x", "y", "z", "qw", "qx", "qy", "qz"] + [f"seed{k + 1}" for k in range(n)])
        for i, t in enumerate(T):
            qx, qy, qz, qw = quat(t[:3, :3])
            seed = list(q0) if i == 0 else [""] * n
            w.writerow([i, *t[:3, 3], qw, qx, qy, qz, *seed])
    t0 = time.perf_counter()
    subprocess.run([ANTIK, "solve", "--robot", name, "--poses", poses, "--out", out, "--trajectory",
                    "--backend", "cpu", "--quiet"], check=True)
    dt = time.perf_counter() - t0
    with open(out) as f:
        rows = list(csv.DictReader(f))
    q = np.array([[float(r[f"q{k + 1}"]) for k in range(n)] for r in rows])
    flags = sum(r["status"] == "branch-change" for r in rows)
    return q, flags, N / dt


def tracik_path(urdf, base, tip, T, q0):
    ik = pytracik.TRAC_IK(base, tip, open(urdf).read(), 0.005, 1e-5, pytracik.Speed)
    seed, out = np.array(q0), []
    t0 = time.perf_counter()
    for t in T:
        qx, qy, qz, qw = quat(t[:3, :3])
        r = pytracik.ik(ik, seed, t[0, 3], t[1, 3], t[2, 3], qx, qy, qz, qw)
        if r[0] > 0:
            seed = np.array(r[1:])
            out.append(seed)
        else:
            out.append(np.full(len(q0), np.nan))
    return np.array(out), N / (time.perf_counter() - t0)


def steps(robot, q, T):
    """The largest joint step over the largest predicted one, and the p99 of the
    per-step ratio (steps between two solved rows only)."""
    dq, pred = [], []
    for k in range(1, len(q)):
        if not (np.isfinite(q[k]).all() and np.isfinite(q[k - 1]).all()):
            continue
        dp = T[k, :3, 3] - T[k - 1, :3, 3]
        dx = np.concatenate([dp, np.zeros(3)])  # the orientation is held
        p = np.abs(np.linalg.pinv(jacobian(robot, q[k - 1])) @ dx).max()
        dq.append(np.abs(q[k] - q[k - 1]).max())
        pred.append(p)
    dq, pred = np.array(dq), np.array(pred)
    return dq.max() / pred.max(), np.percentile(dq / pred, 99), dq


def main():
    print(f"| robot | solver | success | branch changes | largest step / largest predicted | p99 step / predicted | poses/s |")
    print("|---|---|---|---|---|---|---|")
    tmp = tempfile.mkdtemp()
    for name in ["puma560", "ur5", "panda"]:
        robot = antik.Robot.builtin(name)
        if name == "puma560":
            urdf, base, tip = "data/robots/puma560.urdf", "link0", "tool"
        else:
            urdf, base, tip = urdf_of(name, robot)
        lim = robot.limits
        for seed in range(1, 50):
            q0 = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * (0.25 + 0.5 * np.random.default_rng(seed).random(robot.n))
            T = circle(robot.fk(q0))
            q, flags, rate = antik_path(name, T, q0, tmp)
            if score(robot, q, T).all():
                break
        ok = score(robot, q, T)
        big, p99, _ = steps(robot, q, T)
        print(f"| {name} | antik `--trajectory` | {100 * ok.mean():.1f} % | {flags} | {big:.2f} | {p99:.2f} | {rate:,.0f} |")
        qt, rate = tracik_path(urdf, base, tip, T, q0)
        ok = score(robot, qt, T)
        big, p99, dq = steps(robot, qt, T)
        jumps = int((dq > 0.5).sum())
        print(f"| {name} | TRAC-IK `Speed`, seeded by the previous solution | {100 * ok.mean():.1f} % | {jumps} | {big:.2f} | {p99:.2f} | {rate:,.0f} |")


def feasible():
    print("| robot | paths | success | paths with a branch change | largest step / largest predicted: median / p90 / max |")
    print("|---|---|---|---|---|")
    tmp = tempfile.mkdtemp()
    for name in ["panda", "lwr4"]:
        robot = antik.Robot.builtin(name)
        lim = robot.limits
        bigs, ok, changed = [], [], 0
        for seed in range(1, 31):
            rng = np.random.default_rng(seed)
            q0 = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random(robot.n)
            v = rng.normal(size=robot.n)
            v /= np.abs(v).max()
            room = np.minimum(q0 - lim[:, 0], lim[:, 1] - q0) / np.abs(v)
            a = min(0.5, room.min())
            th = np.linspace(0, 4 * np.pi, N, endpoint=False)
            T = robot.fk(q0 + a * np.sin(th)[:, None] * v)
            q, flags, _ = antik_path(name, T, q0, tmp)
            ok.append(score(robot, q, T).mean())
            changed += flags > 0
            bigs.append(steps(robot, q, T)[0])
        print(f"| {name} | 30 | {100 * np.mean(ok):.1f} % | {changed} | {np.median(bigs):.2f} / {np.percentile(bigs, 90):.2f} / {np.max(bigs):.1f} |")


if __name__ == "__main__":
    feasible() if FEASIBLE else main()
