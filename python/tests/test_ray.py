"""Ray Data: a local cluster, 20 000 poses over 2 actors, exactly the answers of one
process."""
import os

import numpy as np
import pytest

import antik

ray = pytest.importorskip("ray") if not os.environ.get("CI") else __import__("ray")


def test_ray_data_matches_one_process():
    import antik.ray

    robot = antik.Robot.builtin("ur5")
    rng = np.random.default_rng(7)
    lim = robot.limits
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((20000, robot.n))
    T = robot.fk(q)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        ds = ray.data.from_items([{"row": i, "pose": T[i]} for i in range(len(T))])
        out = antik.ray.solve(ds, "ur5", batch_size=2500, concurrency=2, backend="cpu",
                              with_worker=True)
        got = sorted(out.take_all(), key=lambda r: r["row"])
    finally:
        ray.shutdown()
    whole = antik.Solver(robot, backend="cpu").solve(T)
    assert len(got) == 20000
    assert len({r["worker"] for r in got}) >= 2, "the poses were solved by at least 2 actors"
    qs = np.stack([np.asarray(r["q"]) for r in got])
    assert np.array_equal(qs, whole.q, equal_nan=True)
    assert all(bool(np.asarray(r["converged"]).all()) for r in got)
