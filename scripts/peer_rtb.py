#!/usr/bin/env python3
"""Peer comparison: the Robotics Toolbox for Python's ik_LM on the same poses as antik.

Builds the arm from the same DH table as antik's built-in, draws N random in-limit
joint vectors (seeded), writes their FK poses to CSV (for `antik solve`), solves each
with ik_LM and scores it as antik does: position error <= POS_TOL, rotation angle <=
ROT_TOL, every joint inside its limits.

usage: scripts/peer_rtb.py ROBOT N OUT.csv      (ROBOT: puma560 | panda)
"""
import math
import sys
import time

import numpy as np
import roboticstoolbox as rtb
from spatialmath import SE3

POS_TOL, ROT_TOL = 1e-5, 1e-4
deg = math.pi / 180


def robot(name):
    if name == "puma560":
        L = [
            rtb.RevoluteDH(d=0.672, a=0, alpha=math.pi / 2, qlim=[-160 * deg, 160 * deg]),
            rtb.RevoluteDH(d=0, a=0.4318, alpha=0, qlim=[-45 * deg, 225 * deg]),
            rtb.RevoluteDH(d=0.15005, a=0.0203, alpha=-math.pi / 2, qlim=[-225 * deg, 45 * deg]),
            rtb.RevoluteDH(d=0.4318, a=0, alpha=math.pi / 2, qlim=[-110 * deg, 170 * deg]),
            rtb.RevoluteDH(d=0, a=0, alpha=-math.pi / 2, qlim=[-100 * deg, 100 * deg]),
            rtb.RevoluteDH(d=0, a=0, alpha=0, qlim=[-266 * deg, 266 * deg]),
        ]
        return rtb.DHRobot(L, name="puma560")
    if name == "panda":
        p2 = math.pi / 2
        L = [
            rtb.RevoluteMDH(a=0.0, d=0.333, alpha=0.0, qlim=[-2.8973, 2.8973]),
            rtb.RevoluteMDH(a=0.0, d=0.0, alpha=-p2, qlim=[-1.7628, 1.7628]),
            rtb.RevoluteMDH(a=0.0, d=0.316, alpha=p2, qlim=[-2.8973, 2.8973]),
            rtb.RevoluteMDH(a=0.0825, d=0.0, alpha=p2, qlim=[-3.0718, -0.0698]),
            rtb.RevoluteMDH(a=-0.0825, d=0.384, alpha=-p2, qlim=[-2.8973, 2.8973]),
            rtb.RevoluteMDH(a=0.0, d=0.0, alpha=p2, qlim=[-0.0175, 3.7525]),
            rtb.RevoluteMDH(a=0.088, d=0.0, alpha=p2, qlim=[-2.8973, 2.8973]),
        ]
        return rtb.DHRobot(L, tool=SE3(0, 0, 0.107), name="panda")
    raise SystemExit(f"unknown robot {name}")


def quat(R):
    from spatialmath.base import r2q
    return r2q(R)  # (w, x, y, z)


def main():
    name, n, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    r = robot(name)
    ets = r.ets()
    rng = np.random.default_rng(1)
    lo, hi = r.qlim[0], r.qlim[1]
    qs = rng.uniform(lo, hi, size=(n, r.n))
    Ts = [ets.eval(q) for q in qs]
    with open(out, "w") as f:
        f.write("id,x,y,z,qw,qx,qy,qz\n")
        for i, T in enumerate(Ts):
            w, x, y, z = quat(T[:3, :3])
            vals = [T[0, 3], T[1, 3], T[2, 3], w, x, y, z]
            f.write(f"{i}," + ",".join(repr(float(v)) for v in vals) + "\n")
    settings = dict(ilimit=30, slimit=100, tol=1e-12, joint_limits=True, method="chan")
    t0 = time.perf_counter()
    sols = [ets.ik_LM(T, **settings) for T in Ts]
    secs = time.perf_counter() - t0
    ok = 0
    for T, s in zip(Ts, sols):
        q = np.asarray(s[0])
        A = ets.eval(q)
        pe = np.linalg.norm(A[:3, 3] - T[:3, 3])
        c = (np.trace(A[:3, :3].T @ T[:3, :3]) - 1) / 2
        re = math.acos(max(-1.0, min(1.0, c)))
        inside = np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
        ok += pe <= POS_TOL and re <= ROT_TOL and inside
    print(f"{name}: roboticstoolbox-python {rtb.__version__} ets.ik_LM({settings}): "
          f"{n} poses, success {100 * ok / n:.2f}%, {secs:.2f} s, {n / secs:.0f} poses/s (one core)")


if __name__ == "__main__":
    main()
