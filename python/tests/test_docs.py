"""The README's Python examples run as written: the first block as it is, the Ray
block (which reads `poses.csv`, as `antik sample` writes it) in a scratch folder
holding such a file, on a local cluster."""
import csv
import os
import pathlib
import re

import numpy as np
import pytest

import antik

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def blocks():
    return re.findall(r"^```python\n(.*?)^```$", README.read_text(), re.S | re.M)


def _quaternion(r):
    """The unit quaternion (w, x, y, z) of rotation matrix `r`."""
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    if tr > 0:
        s = 2 * np.sqrt(tr + 1)
        return [s / 4, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    if r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2 * np.sqrt(1 + r[0, 0] - r[1, 1] - r[2, 2])
        return [(r[2, 1] - r[1, 2]) / s, s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    if r[1, 1] > r[2, 2]:
        s = 2 * np.sqrt(1 + r[1, 1] - r[0, 0] - r[2, 2])
        return [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s]
    s = 2 * np.sqrt(1 + r[2, 2] - r[0, 0] - r[1, 1])
    return [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4]


def test_the_readme_has_its_two_python_examples():
    b = blocks()
    assert len(b) == 2 and "antik.Solver" in b[0] and "antik.ray.solve" in b[1]


def test_the_readme_s_python_example_runs():
    scope = {}
    exec(compile(blocks()[0], "README.md", "exec"), scope)
    assert scope["out"].converged[:, 0].all()
    assert np.isfinite(scope["near"].q[:, 0]).all()
    assert scope["traj"].max_step.shape == (2,)
    assert scope["poses"].shape == (1000, 7) and scope["joints"].shape == (1000, 7)


def test_the_readme_s_ray_example_runs(tmp_path, monkeypatch):
    ray = pytest.importorskip("ray") if not os.environ.get("CI") else __import__("ray")
    robot = antik.Robot.builtin("ur5")
    rng = np.random.default_rng(3)
    lim = robot.limits
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((200, robot.n))
    T = robot.fk(q)
    with open(tmp_path / "poses.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "row", "x", "y", "z", "qw", "qx", "qy", "qz"])
        for i, t in enumerate(T):
            quat = _quaternion(t[:3, :3])
            w.writerow([f"s{i}", i, *t[:3, 3], *quat])
    monkeypatch.chdir(tmp_path)
    code = blocks()[1].replace("ray.init()", "ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)")
    scope = {}
    try:
        exec(compile(code, "README.md", "exec"), scope)
        rows = scope["out"].count()
    finally:
        ray.shutdown()
    assert (tmp_path / "solutions").is_dir()
    assert rows == 200
