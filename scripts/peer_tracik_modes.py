#!/usr/bin/env python3
"""antik's preferences beside TRAC-IK's solve types (pytracik, from PyPI), one thread
each, on the same arms and poses, scored alike with antik's FK (1e-5 robot units,
1e-4 rad, inside the limits):

- closest (PUMA 560 and Panda): seeds 0.1-0.3 rad (each joint) from a known
  solution; antik prefer="closest" against TRAC-IK `Distance` (5 ms). Reported:
  success, the seed's branch (every joint within 0.3 rad of the known solution),
  mean Euclidean joint distance to the seed on the poses both solve, on how many of
  those each is nearer than the other by more than 1e-4 rad, poses/s.
- manipulability: antik prefer="manipulability" (and "first") against TRAC-IK
  `Manip1` (sqrt(det(J J^T)), seeded at mid-limits) at 5 ms and at antik's own time
  per pose. Reported: success, the manipulability's p10 / p50 (the same numeric
  Jacobian for both), poses/s.

The PUMA 560 uses data/robots/puma560.urdf; the Panda and the LWR 4 get a URDF
generated here from their DH tables (those of crates/antik-core/src/robot/builtin.rs), checked to give
antik's built-in FK to 1e-9 before use.

Usage: RAYON_NUM_THREADS=1 scripts/peer_tracik_modes.py [N]
"""
import os
import sys
import tempfile
import time

import numpy as np
import pytracik

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import antik  # noqa: E402
from prefer import manipulability  # noqa: E402

N = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 500
PI2 = np.pi / 2

# (d, a, alpha) a joint, as crates/antik-core/src/robot/builtin.rs.
DH = {
    "panda": ("modified", [(0.333, 0, 0), (0, 0, -PI2), (0.316, 0, PI2), (0, 0.0825, PI2),
                           (0.384, -0.0825, -PI2), (0, 0, PI2), (0, 0.088, PI2)], 0.107),
    "lwr4": ("standard", [(0.31, 0, PI2), (0, 0, -PI2), (0.40, 0, -PI2), (0, 0, PI2),
                          (0.39, 0, PI2), (0, 0, -PI2), (0.078, 0, 0)], 0.0),
}


def urdf_of(name, robot):
    conv, rows, flange = DH[name]
    lim = robot.limits
    n = len(rows)
    origins = []
    if conv == "modified":
        # T_i = Rx(alpha) Tx(a) Rz(theta) Tz(d) = Trans(a, -d sin alpha, d cos alpha) Rx(alpha) Rz(theta)
        for d, a, al in rows:
            origins.append(((a, -d * np.sin(al), d * np.cos(al)), (al, 0, 0)))
        tool = ((0, 0, flange), (0, 0, 0))
    else:
        # joint i at the previous row's Tz(d) Tx(a) Rx(alpha)
        origins.append(((0, 0, 0), (0, 0, 0)))
        for d, a, al in rows[:-1]:
            origins.append(((a, 0, d), (al, 0, 0)))
        d, a, al = rows[-1]
        tool = ((a, 0, d), (al, 0, 0))
    origins = [(tuple(map(float, o)), tuple(map(float, r))) for o, r in origins]
    tool = (tuple(map(float, tool[0])), tuple(map(float, tool[1])))
    links = "".join(f'<link name="l{i}"/>' for i in range(n + 1)) + '<link name="tool"/>'
    joints = ""
    for i, ((x, y, z), (r, p, w)) in enumerate(origins):
        joints += (f'<joint name="j{i + 1}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                   f'<origin xyz="{x!r} {y!r} {z!r}" rpy="{r!r} {p!r} {w!r}"/><axis xyz="0 0 1"/>'
                   f'<limit lower="{float(lim[i, 0])!r}" upper="{float(lim[i, 1])!r}" effort="1" velocity="1"/></joint>')
    (x, y, z), (r, p, w) = tool
    joints += (f'<joint name="flange" type="fixed"><parent link="l{n}"/><child link="tool"/>'
               f'<origin xyz="{x!r} {y!r} {z!r}" rpy="{r!r} {p!r} {w!r}"/></joint>')
    text = f'<?xml version="1.0"?><robot name="{name}">{links}{joints}</robot>'
    path = os.path.join(tempfile.mkdtemp(), f"{name}.urdf")
    with open(path, "w") as f:
        f.write(text)
    check = antik.Robot.from_urdf(path, "l0", "tool")
    q = random_q(robot, 50, 1)
    assert np.abs(check.fk(q) - robot.fk(q)).max() < 1e-9, f"{name}: generated URDF differs"
    return path, "l0", "tool"


def random_q(robot, n, seed):
    rng = np.random.default_rng(seed)
    lim = robot.limits
    return lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((n, robot.n))


def quat(m):
    # (qx, qy, qz, qw) of a rotation matrix, robust for any angle.
    t = np.trace(m)
    if t > 0:
        s = 2 * np.sqrt(1 + t)
        return ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    i = int(np.argmax(np.diag(m)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * np.sqrt(1 + m[i, i] - m[j, j] - m[k, k])
    v = [0.0, 0.0, 0.0]
    v[i] = s / 4
    v[j] = (m[j, i] + m[i, j]) / s
    v[k] = (m[k, i] + m[i, k]) / s
    return (v[0], v[1], v[2], (m[k, j] - m[j, k]) / s)


def score(robot, q, T):
    lim = robot.limits
    ok = np.isfinite(q).all(axis=1)
    qq = np.where(np.isfinite(q), q, 0.0)
    ok &= ((qq >= lim[:, 0]) & (qq <= lim[:, 1])).all(axis=1)
    A = robot.fk(qq)
    pos = np.linalg.norm(A[:, :3, 3] - T[:, :3, 3], axis=1)
    r = A[:, :3, :3].swapaxes(1, 2) @ T[:, :3, :3]
    w = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    rot = np.arctan2(0.5 * np.linalg.norm(w, axis=1), 0.5 * (np.trace(r, axis1=1, axis2=2) - 1))
    return ok & (pos <= 1e-5) & (rot <= 1e-4)


def tracik(urdf, base, tip, T, seeds, timeout, kind):
    ik = pytracik.TRAC_IK(base, tip, open(urdf).read(), timeout, 1e-5, kind)
    out = []
    t0 = time.perf_counter()
    for t, s in zip(T, seeds):
        qx, qy, qz, qw = quat(t[:3, :3])
        r = pytracik.ik(ik, s, t[0, 3], t[1, 3], t[2, 3], qx, qy, qz, qw)
        out.append(r[1:] if r[0] > 0 else np.full(len(s), np.nan))
    return np.array(out), len(T) / (time.perf_counter() - t0)


def closest():
    print("| closest, seeds 0.1-0.3 rad from a known solution | success | seed's branch | mean distance to the seed (poses both solve) | poses nearer by > 1e-4 rad | poses/s |")
    print("|---|---|---|---|---|---|")
    for name in ["puma560", "panda"]:
        if name == "puma560":
            robot = antik.Robot.from_urdf("data/robots/puma560.urdf", "link0", "tool")
            urdf, base, tip = "data/robots/puma560.urdf", "link0", "tool"
        else:
            robot = antik.Robot.builtin(name)
            urdf, base, tip = urdf_of(name, robot)
        lim = robot.limits
        q = random_q(robot, N, 11)
        T = robot.fk(q)
        rng = np.random.default_rng(3)
        d = rng.uniform(0.1, 0.3, q.shape) * rng.choice([-1, 1], q.shape)
        seeds = np.clip(q + d, lim[:, 0], lim[:, 1])
        qt, rate = tracik(urdf, base, tip, T, seeds, 0.005, pytracik.Distance)
        rows = [(f"{name}: TRAC-IK `Distance`, 5 ms", qt, rate)]
        s = antik.Solver(robot, backend="cpu", prefer="closest")
        t0 = time.perf_counter()
        out = s.solve(T, q0=seeds)
        rows.append((f'{name}: antik `prefer="closest"`', out.q[:, 0], N / (time.perf_counter() - t0)))
        both = score(robot, rows[0][1], T) & score(robot, rows[1][1], T)
        dist = [np.linalg.norm(np.nan_to_num(r[1]) - seeds, axis=1) for r in rows]
        for i, (label, sol, rate) in enumerate(rows):
            ok = score(robot, sol, T)
            branch = ok & (np.abs(np.nan_to_num(sol, nan=1e9) - q).max(axis=1) < 0.3)
            nearer = (both & (dist[i] < dist[1 - i] - 1e-4)).sum()
            print(f"| {label} | {100 * ok.mean():.1f} % | {100 * branch.mean():.1f} % | {dist[i][both].mean():.4f} rad | {nearer} | {rate:,.0f} |")


def manip():
    print()
    print("| manipulability | success | sqrt(det(J Jᵀ)) p10 / p50 | poses/s |")
    print("|---|---|---|---|")
    for name in ["panda", "lwr4"]:
        robot = antik.Robot.builtin(name)
        urdf, base, tip = urdf_of(name, robot)
        lim = robot.limits
        T = robot.fk(random_q(robot, N, 11))
        mid = np.tile((lim[:, 0] + lim[:, 1]) / 2, (N, 1))
        rows = []
        for prefer in ["first", "manipulability"]:
            s = antik.Solver(robot, backend="cpu", prefer=prefer)
            t0 = time.perf_counter()
            out = s.solve(T)
            rows.append((f'{name}: antik `prefer="{prefer}"`', out.q[:, 0], N / (time.perf_counter() - t0)))
        own = 1.0 / rows[-1][2]
        for budget in [0.005, own]:
            qt, rate = tracik(urdf, base, tip, T, mid, budget, pytracik.Manip1)
            rows.append((f"{name}: TRAC-IK `Manip1`, {budget * 1e3:.2f} ms", qt, rate))
        for label, sol, rate in rows:
            ok = score(robot, sol, T)
            w = np.array([manipulability(robot, x) for x in sol[ok]])
            print(f"| {label} | {100 * ok.mean():.1f} % | {np.percentile(w, 10):.4f} / {np.median(w):.4f} | {rate:,.0f} |")


if __name__ == "__main__":
    closest()
    manip()
