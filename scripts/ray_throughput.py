"""Ray Data throughput of antik.ray on a local cluster, for 1 and 2 actors.

    python scripts/ray_throughput.py [N] [RUNS]      (defaults: 40000 poses, 2 runs)

Random reachable PUMA 560 poses (uniform joints inside the limits, through
Robot.fk) go into a dataset from ray.data.from_items with a `row` and a (4, 4)
`pose` column; each actor runs one solver on one thread (CPU backend). Reported:
poses/s of the whole map_batches pass (materialised), per actor count, and the
plain one-process Solver.solve on one thread for comparison. The result of every
run is checked against the one-process answer.
"""
import os
import sys
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np
import ray

import antik
import antik.ray

N = int(sys.argv[1]) if len(sys.argv) > 1 else 40000
RUNS = int(sys.argv[2]) if len(sys.argv) > 2 else 2

robot = antik.Robot.builtin("puma560")
rng = np.random.default_rng(11)
lim = robot.limits
T = robot.fk(lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((N, robot.n)))

solver = antik.Solver(robot, backend="cpu")
t0 = time.perf_counter()
whole = solver.solve(T)
plain = N / (time.perf_counter() - t0)
print(f"Solver.solve, one process, 1 thread: {plain:,.0f} poses/s")

ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
         runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1"}})
try:
    ds = ray.data.from_items([{"row": i, "pose": T[i]} for i in range(N)]).materialize()
    for actors in (1, 2):
        for run in range(RUNS):
            t0 = time.perf_counter()
            out = antik.ray.solve(ds, "puma560", batch_size=4096, concurrency=actors,
                                  backend="cpu").materialize()
            dt = time.perf_counter() - t0
            got = sorted(out.take_all(), key=lambda r: r["row"])
            qs = np.stack([np.asarray(r["q"]) for r in got])
            same = np.array_equal(qs, whole.q, equal_nan=True)
            print(f"{actors} actor(s), run {run + 1}: {N / dt:,.0f} poses/s"
                  f" ({dt:.2f} s; identical to one process: {same})")
finally:
    ray.shutdown()
