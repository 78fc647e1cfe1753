#!/usr/bin/env python3
"""Speed of `Solver.plan_path` (the planner of `antik path`) beside the greedy
`Solver.solve_trajectory` (`antik solve --trajectory`), IK included, for the tables of
docs/BENCHMARKS.md.

Paths: FK along a straight joint-space line from a random configuration in the middle
half of every joint's range to one at most 0.6 rad away on each joint (seeded; the
same paths for both). Each row is the median of REPEAT calls (min–max beside it)
over PATHS paths, one call a path. Run with one thread:

    RAYON_NUM_THREADS=1 scripts/path_tables.py [REPEAT]

Rows: the three closed-form arms at 60 and 100 waypoints (every branch, every 2π
copy); the IRB 140 with a free tool z axis sampled at 10 angles (about 100 solutions
a rung); the Panda with 8 and 32 sampled solutions a rung, with and without a free z
axis (±0.3 rad every 0.3), smoothing on and fresh samples every 10 waypoints (the
defaults). The cost ratio counts greedy's steps as the plan's: the L2 steps that
are no jumps.
"""
import statistics
import sys
import time

import numpy as np

import antik


def line(robot, n, rng):
    lim = robot.limits
    mid, half = lim.mean(axis=1), (lim[:, 1] - lim[:, 0]) / 4.0
    q0 = mid + rng.uniform(-1, 1, robot.n) * half
    q1 = np.clip(q0 + rng.uniform(-0.6, 0.6, robot.n), lim[:, 0], lim[:, 1])
    t = np.linspace(0.0, 1.0, n)[:, None]
    return robot.fk(q0 + t * (q1 - q0))


def timed(f, repeat):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        ts.append((time.perf_counter() - t) * 1e3)
    return statistics.median(ts), min(ts), max(ts), out


def main():
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    rows = []
    cases = [
        ("puma560", 60, "all", None), ("puma560", 100, "all", None),
        ("irb140", 60, "all", None), ("irb140", 100, "all", None),
        ("ur5", 60, "all", None), ("ur5", 100, "all", None),
        ("irb140", 100, "all", ("z", (-np.pi, np.pi), 2 * np.pi / 10)),
        ("panda", 60, 8, None), ("panda", 60, 32, None),
        ("panda", 60, 8, ("z", (-0.3, 0.3), 0.3)),
        ("panda", 100, 32, ("z", (-0.3, 0.3), 0.3)),
    ]
    for name, n, sols, free in cases:
        robot = antik.Robot.builtin(name)
        rng = np.random.default_rng(11)
        path = line(robot, n, rng)
        planner = antik.Solver(robot, backend="cpu", solutions=sols)
        greedy = antik.Solver(robot, backend="cpu")
        kw = {}
        if free:
            kw = {"free_axis": free[0], "free_range": free[1], "free_step": free[2]}
        pm, plo, phi, plan = timed(lambda: planner.plan_path(path, **kw), repeat)
        gm, _, _, res = timed(lambda: greedy.solve_trajectory(path), repeat)
        steps = res.max_step[1:]
        gjumps = int(np.nansum(steps > 0.5))
        # Greedy's cost as the plan counts it: the L2 steps that are no jumps.
        q = np.asarray(res.q).reshape(len(path), -1)[:, :robot.n]
        d = np.linalg.norm(np.diff(q, axis=0), axis=1)
        small = np.abs(np.diff(q, axis=0)).max(axis=1) <= 0.5
        gcost = float(np.nansum(np.where(small, d, 0.0)))
        rung = float(np.median(plan["rung"]))
        rows.append(f"| {name} | {n} | {sols} | {'z ' + str(round(free[2], 2)) if free else '–'} "
                    f"| {rung:.0f} | {pm:.2f} ms ({plo:.2f}–{phi:.2f}) | {gm:.2f} ms "
                    f"| {plan['jumps']} / {gjumps} | {plan['cost'] / gcost:.3f} |")
        print(rows[-1], flush=True)
    print("| arm | waypoints | solutions | free axis, step | rung (median) | plan | greedy | jumps plan / greedy | cost plan / greedy |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
