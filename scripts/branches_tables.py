"""docs/BENCHMARKS.md's "Every branch" tables: `solutions="all"` against IK-Geo (the
analytic subproblem solver, package `ik_geo`) on the same random reachable poses,
one thread each: throughput (median of 3 runs) and recall of IK-Geo's in-limit
branches at 0.01 rad. Run from the repository root with the Python package
installed (`pip install ./python ik_geo`):

    RAYON_NUM_THREADS=1 python scripts/branches_tables.py [POSES]
"""
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("RAYON_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python" / "tests"))
import antik  # noqa: E402
from test_branches import MERGE, distance, ik_geo_robot, reference  # noqa: E402

ARMS = [("ur5", "parallel"), ("puma560", "spherical"), ("irb140", "spherical"),
        ("kr5", "spherical")]


def median_time(f, runs=3):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def arm_row(name, kind, poses):
    robot = antik.Robot.builtin(name)
    geo, t0 = ik_geo_robot(robot, kind)
    rng = np.random.default_rng(1)
    lim = robot.limits
    qs = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((poses, robot.n))
    targets = robot.fk(qs)
    cols = [((t[:3, :3] @ t0[:3, :3].T).T.tolist(), t[:3, 3].tolist()) for t in targets]
    t_geo, _ = median_time(lambda: [geo.get_ik(r, p) for r, p in cols])
    solver = antik.Solver(robot, backend="cpu", solutions="all")
    t_antik, res = median_time(lambda: solver.solve(targets))
    known = hit = extra = 0
    for p, t in enumerate(targets):
        refs = reference(geo, t0, robot, t)
        got = [res.q[p, k] for k in range(res.q.shape[1]) if res.converged[p, k]]
        known += len(refs)
        hit += sum(any(distance(r, g) <= MERGE for g in got) for r in refs)
        extra += sum(all(distance(r, g) > MERGE for r in refs) for g in got)
    return (name, poses / t_geo, poses / t_antik, hit / known, known / poses, extra)


def main():
    poses = int(sys.argv[1]) if len(sys.argv) > 1 else 5000
    print(f"{poses} random reachable poses an arm, one thread "
          f"(RAYON_NUM_THREADS={os.environ['RAYON_NUM_THREADS']}), median of 3 runs\n")
    print("| arm | IK-Geo poses/s | antik poses/s | antik ÷ IK-Geo | recall of IK-Geo's "
          "branches | branches a pose | solutions that are no branch |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, kind in ARMS:
        name, g, a, rec, per, extra = arm_row(name, kind, poses)
        print(f"| {name} | {g:,.0f} | {a:,.0f} | {a / g:.2f} | {100 * rec:.3f} % | "
              f"{per:.3f} | {extra} |")


if __name__ == "__main__":
    main()
