"""Reachability maps from Python: every reached query confirmed by an FK written
here from the published DH table (no antik code), the arrays' shapes, parts merged
equal to the whole map, and Ray tasks giving the one-process map."""
import os

import numpy as np
import pytest

import antik
from test_collision import link_frames, quat_matrix


def test_reached_queries_are_confirmed_by_an_independent_fk():
    robot = antik.Robot.builtin("ur5")
    m = antik.reach(robot, resolution=0.2, orientations=12, keep_solutions=True,
                    backend="cpu")
    V, O = m["reached"].shape
    assert O == 12 and m["centers"].shape == (V, 3) and m["q"].shape == (V, O, 6)
    assert V == int(np.prod(m["shape"]))
    assert np.allclose(np.linalg.norm(m["orientations"], axis=1), 1.0)
    assert np.array_equal(m["index"], m["reached"].mean(axis=1))
    lim = robot.limits
    hits = np.argwhere(m["reached"])
    assert len(hits) > 200
    for v, o in hits:
        q = m["q"][v, o]
        assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1])
        t = link_frames("ur5", q)["tool"]
        w, x, y, z = m["orientations"][o]
        want = quat_matrix(w, x, y, z)
        assert np.linalg.norm(t[:3, 3] - m["centers"][v]) <= 1e-5 + 1e-9
        cos = np.clip((np.trace(t[:3, :3].T @ want) - 1) / 2, -1, 1)
        assert np.arccos(cos) <= 1e-4 + 1e-9
    # Unreached queries have no solution; rejected ones are unreached.
    assert np.isnan(m["q"][~m["reached"]]).all()
    assert not (m["reached"] & m["rejected"]).any()


def test_parts_merge_into_the_whole_map_and_bad_options_are_named():
    robot = antik.Robot.builtin("puma560")
    kw = dict(resolution=0.25, orientations=6, block=2, backend="cpu")
    whole = antik.reach(robot, **kw)
    parts = [antik.reach(robot, part=(k, 3), **kw) for k in range(3)]
    merged = antik.merge_reach(parts)
    assert np.array_equal(merged["reached"], whole["reached"])
    assert np.array_equal(merged["index"], whole["index"])
    with pytest.raises(ValueError, match="resolution"):
        antik.reach(robot, resolution=-1)
    with pytest.raises(ValueError, match="bounds"):
        antik.reach(robot, bounds=(0, 1, 0, 1))
    with pytest.raises(ValueError, match="part"):
        antik.reach(robot, part=(3, 3), **kw)
    with pytest.raises(ValueError, match="part"):
        antik.reach(robot, part=(-1, 3), **kw)
    with pytest.raises(ValueError, match="orientations"):
        antik.reach(robot, orientations=-2)
    with pytest.raises(ValueError, match="block"):
        antik.reach(robot, block=0)


def test_merge_reach_refuses_parts_of_other_maps_with_value_errors():
    robot = antik.Robot.builtin("puma560")
    kw = dict(resolution=0.25, orientations=6, block=2, backend="cpu")
    parts = [antik.reach(robot, part=(k, 3), **kw) for k in range(3)]
    whole = antik.reach(robot, **kw)
    assert antik.merge_reach(reversed(parts))["solved"] == whole["solved"]
    assert isinstance(whole["fingerprint"], str) and whole["part"] is None
    assert parts[1]["part"] == (1, 3) and parts[1]["fingerprint"] == whole["fingerprint"]
    # Other bounds with the same grid shape, another robot, other tolerances.
    b = whole["bounds"] + 0.01
    shifted = antik.reach(robot, part=(2, 3), bounds=[b[0], b[1], b[2], b[3], b[4], b[5]], **kw)
    assert np.array_equal(shifted["shape"], whole["shape"])
    other = antik.reach(antik.Robot.builtin("irb140"), part=(2, 3),
                        bounds=list(whole["bounds"]), **kw)
    tol = antik.reach(robot, part=(2, 3), pos_tol=1e-4, **kw)
    kept = antik.reach(robot, part=(2, 3), keep_solutions=True, **kw)
    for bad, why in [
        (parts[:2] + [shifted], "another map"),
        (parts[:2] + [other], "another map"),
        (parts[:2] + [tol], "another map"),
        (parts[:2] + [kept], "another map"),
        (parts + [parts[1]], "again"),
        (parts[:2], "missing"),
        ([whole], "whole map"),
        ([], "nothing"),
    ]:
        with pytest.raises(ValueError, match=why):
            antik.merge_reach(bad)
    broken = dict(parts[0])
    del broken["reached"]
    with pytest.raises(ValueError, match="reached"):
        antik.merge_reach([broken] + parts[1:])


def test_a_map_beyond_its_memory_raises_before_it_is_made():
    robot = antik.Robot.builtin("ur5")
    with pytest.raises(MemoryError, match="MiB"):
        antik.reach(robot, orientations=20000, keep_solutions=True, backend="cpu")
    with pytest.raises(MemoryError):
        antik.reach(robot, resolution=0.3, orientations=50, max_memory=1, backend="cpu")


ray = pytest.importorskip("ray") if not os.environ.get("CI") else __import__("ray")


def test_ray_tasks_give_the_one_process_map():
    import antik.ray

    robot = antik.Robot.builtin("ur5")
    kw = dict(resolution=0.25, orientations=8, block=2, backend="cpu", keep_solutions=True)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        got = antik.ray.reach("ur5", parts=3, **kw)
    finally:
        ray.shutdown()
    whole = antik.reach(robot, **kw)
    assert np.array_equal(got["reached"], whole["reached"])
    assert np.array_equal(got["q"], whole["q"], equal_nan=True)
