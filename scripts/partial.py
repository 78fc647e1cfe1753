#!/usr/bin/env python3
"""Partial poses: success and poses/s of position-only solving on every built-in
arm, and of position plus tool axis on PUMA 560 with its wrist roll held (five
joints), one thread, each answer checked again by fk. Positions come from FK of
random joints inside the limits; position-only targets get a uniformly random
orientation (which the solve must ignore); the tool-axis targets are full FK poses
whose twist about the tool axis the five joints cannot follow. The whole-pose solve
of the same targets is shown beside them. Needs the antik Python package.
Usage: RAYON_NUM_THREADS=1 scripts/partial.py [N]"""
import sys
import time

import numpy as np

import antik

N = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
INF = float("inf")


def random_q(robot, n, seed):
    rng = np.random.default_rng(seed)
    lim = robot.limits
    return lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((n, robot.n))


def run(solver, poses):
    t0 = time.perf_counter()
    out = solver.solve(poses)
    return out, len(poses) / (time.perf_counter() - t0)


print(f"| robot | mode | success (checked by fk) | whole pose, same targets | poses/s |")
print("|---|---|---|---|---|")
for name in ["paper", "puma560", "stanford", "kr5", "irb140", "ur5", "panda", "lwr4"]:
    robot = antik.Robot.builtin(name)
    T = robot.fk(random_q(robot, N, 1))
    rng = np.random.default_rng(2)
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    poses = np.concatenate([T[:, :3, 3], quat], axis=1)
    out, rate = run(antik.Solver(robot, backend="cpu", position_only=True), poses)
    q = out.q[:, 0, :]
    ok = out.converged[:, 0] & (np.abs(robot.fk(np.nan_to_num(q))[:, :3, 3] - T[:, :3, 3]).max(axis=1) < 1.8e-5)
    whole, _ = run(antik.Solver(robot, backend="cpu"), poses)
    print(f"| {name} | position only | {100 * ok.mean():.2f} % | {100 * whole.converged[:, 0].mean():.1f} % | {rate:,.0f} |")

puma = antik.Robot.builtin("puma560")
T = puma.fk(random_q(puma, N, 3))
tool_axis = antik.Solver(puma, backend="cpu", fix={6: 0.3}, tol=(1e-5, 1e-5, 1e-5, 1e-4, 1e-4, INF))
out, rate = run(tool_axis, T)
q = np.nan_to_num(out.q[:, 0, :])
F = puma.fk(q)
axis_ok = np.einsum("ij,ij->i", F[:, :3, 2], T[:, :3, 2]) > np.cos(1.5e-4)
pos_ok = np.abs(F[:, :3, 3] - T[:, :3, 3]).max(axis=1) < 1.8e-5
ok = out.converged[:, 0] & axis_ok & pos_ok
whole, _ = run(antik.Solver(puma, backend="cpu", fix={6: 0.3}), T)
print(f"| puma560, joint 6 held | position + tool axis | {100 * ok.mean():.2f} % | {100 * whole.converged[:, 0].mean():.1f} % | {rate:,.0f} |")
