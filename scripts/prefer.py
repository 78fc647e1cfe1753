#!/usr/bin/env python3
"""Preferences among solutions: the distribution of the margin to the joint limits
and of the manipulability sqrt(det(J J^T)) of the returned solution with
prefer="first", "margin" and "manipulability", on random reachable poses, one
thread. Needs the antik Python package (pip install ./python).
Usage: RAYON_NUM_THREADS=1 scripts/prefer.py [ROBOTS...]"""
import sys
import time

import numpy as np

import antik


def margin(q, lim):
    r = lim[:, 1] - lim[:, 0]
    return np.min(np.minimum(q - lim[:, 0], lim[:, 1] - q) / r, axis=-1)


def jacobian(robot, q, h=1e-6):
    """The geometric Jacobian by central differences of FK: translation, and the
    rotation vector of R(q + h e_k) R(q - h e_k)^T / 2h."""
    n = robot.n
    J = np.zeros((6, n))
    for k in range(n):
        dq = np.zeros(n)
        dq[k] = h
        a, b = robot.fk(q - dq), robot.fk(q + dq)
        J[:3, k] = (b[:3, 3] - a[:3, 3]) / (2 * h)
        w = b[:3, :3] @ a[:3, :3].T
        J[3:, k] = np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / (4 * h)
    return J


def manipulability(robot, q, h=1e-6):
    J = jacobian(robot, q, h)
    return np.sqrt(max(np.linalg.det(J @ J.T), 0.0))


def main():
    robots = sys.argv[1:] or ["panda", "lwr4"]
    print("| robot | prefer | success | margin p10 / p50 | manipulability p10 / p50 | poses/s |")
    print("|---|---|---|---|---|---|")
    for name in robots:
        robot = antik.Robot.builtin(name)
        lim = robot.limits
        rng = np.random.default_rng(11)
        q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((500, robot.n))
        T = robot.fk(q)
        for prefer in ["first", "margin", "manipulability"]:
            s = antik.Solver(robot, backend="cpu", prefer=prefer)
            t0 = time.perf_counter()
            out = s.solve(T)
            dt = time.perf_counter() - t0
            sol = out.q[:, 0, :]
            m = margin(sol, lim)
            w = np.array([manipulability(robot, x) for x in sol])
            print(f"| {name} | {prefer} | {100 * out.converged[:, 0].mean():.1f} % | "
                  f"{np.percentile(m, 10):.3f} / {np.median(m):.3f} | "
                  f"{np.percentile(w, 10):.4f} / {np.median(w):.4f} | {len(T) / dt:.0f} |")


if __name__ == "__main__":
    main()
