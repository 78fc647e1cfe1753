"""Base placement: ``antik.place`` finds a base known by construction, agrees with
``antik place`` on the same map (every array), refuses another robot's map and bad
options with ValueError, and ``antik.ray.place`` gives the one-process answer."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import antik

ROOT = pathlib.Path(__file__).resolve().parents[2]


def rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def tasks_from(robot, base, n, seed):
    rng = np.random.default_rng(seed)
    lim = robot.limits
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((n, robot.n))
    return base @ robot.fk(q)


@pytest.fixture(scope="module")
def ur5_map():
    robot = antik.Robot.builtin("ur5")
    return antik.reach(robot, resolution=0.15, orientations=20, backend="cpu")


def test_a_base_known_by_construction_is_found(ur5_map):
    robot = antik.Robot.builtin("ur5")
    base = rz(0.0)
    base[:3, 3] = (0.45, -0.3, 0.0)
    T = tasks_from(robot, base, 25, 3)
    p = antik.place(robot, T, region=(0.0, 0.9, -0.6, 0.0), step=0.15, yaw_steps=4,
                    map=ur5_map, backend="cpu")
    assert p["score"].shape == (7, 5, 4)
    assert p["candidates"].shape[0] >= 10 and p["candidates"].shape[1] == 3
    assert p["confirmed"][0] == 1.0
    assert np.hypot(*(p["candidates"][0, :2] - (0.45, -0.3))) < 0.15 + 1e-9
    assert p["reached"].all() and np.isfinite(p["q"]).all()
    # The solutions reach the tasks from the best base, by the robot's FK.
    x, y, yaw = p["candidates"][0]
    b = rz(yaw)
    b[:3, 3] = (x, y, 0.0)
    got = b @ robot.fk(p["q"])
    assert np.abs(got[:, :3, 3] - T[:, :3, 3]).max() < 1e-4
    assert np.all(np.diff(p["confirmed"]) <= 0)


def test_another_robots_map_and_bad_options_raise(ur5_map):
    panda = antik.Robot.builtin("panda")
    T = np.eye(4)[None]
    with pytest.raises(ValueError, match="robot `ur5`"):
        antik.place(panda, T, region=(0, 1, 0, 1), map=ur5_map)
    ur5 = antik.Robot.builtin("ur5")
    with pytest.raises(ValueError, match="pos_tol"):
        antik.place(ur5, T, region=(0, 1, 0, 1), map=ur5_map, pos_tol=1e-3)
    for kw, says in [(dict(region=(1, 0, 0, 1)), "empty"), (dict(region=(0, 1, 0)), "four"),
                     (dict(region=(0, 1, 0, 1), yaw_steps=0), "yaw_steps"),
                     (dict(region=(0, 1, 0, 1), confirm=0), "confirm"),
                     (dict(region=(0, 1, 0, 1), step=0.0), "step"),
                     (dict(region=(0, 1, 0, 1), mount=(0, 0, 0, 2, 0, 0, 0)), "mount"),
                     (dict(region=(0, 1, 0, 1), z=0.0, z_range=(0, 1, 0.5)), "z_range")]:
        with pytest.raises(ValueError, match=says):
            antik.place(ur5, T, map=ur5_map, **kw)
    bad = np.eye(4)[None].copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="tasks: row 0"):
        antik.place(ur5, bad, region=(0, 1, 0, 1), map=ur5_map)


def test_agrees_with_the_command_line(tmp_path):
    exe = next((p for p in (ROOT / "target/release/antik", ROOT / "target/debug/antik")
                if p.exists()), None)
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("no antik binary: run cargo build first")
        pytest.skip("no antik binary (cargo build)")
    m, out = tmp_path / "m.npz", tmp_path / "p.npz"
    subprocess.run([str(exe), "reach", "--robot", "ur5", "--resolution", "0.2",
                    "--orientations", "8", "--quiet", "--out", str(m)], check=True)
    robot = antik.Robot.builtin("ur5")
    base = rz(0.7)
    base[:3, 3] = (0.2, 0.1, 0.1)
    T = tasks_from(robot, base, 8, 5)
    quat = np.array([[*t[:3, 3], *quat_of(t[:3, :3])] for t in T])
    csv = tmp_path / "t.csv"
    np.savetxt(csv, quat, delimiter=",", header="x,y,z,qw,qx,qy,qz", comments="", fmt="%.17g")
    args = ["--region", "-0.2,0.6,-0.2,0.4", "--step", "0.2", "--yaw-steps", "4",
            "--z-range", "0,0.2,0.1", "--confirm", "6", "--mount", "0,0,0,1,0,0,0"]
    subprocess.run([str(exe), "place", "--robot", "ur5", "--tasks", str(csv), "--map", str(m),
                    "--out", str(out), "--quiet", *args], check=True, capture_output=True)
    cli = np.load(out)
    py = antik.place(robot, quat, region=(-0.2, 0.6, -0.2, 0.4), step=0.2, yaw_steps=4,
                     z_range=(0, 0.2, 0.1), confirm=6, map=m, backend="cpu")
    for k in ("score", "estimate", "blocked", "candidates", "confirmed", "reached",
              "candidate_reached"):
        assert np.array_equal(py[k], cli[k]), k
    assert np.allclose(py["candidate_q"], cli["candidate_q"], equal_nan=True, atol=1e-9)
    assert np.allclose(py["q"], cli["q"], equal_nan=True, atol=1e-9)
    # The six confirmed by the vote, and the climb's from the best of them.
    assert py["candidates"].shape[0] >= 6 and py["candidates"].shape[1] == 4


def quat_of(r):
    w = np.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return w, x, y, z


def test_ray_place_gives_the_one_process_answer(ur5_map):
    ray = pytest.importorskip("ray") if not os.environ.get("CI") else __import__("ray")
    import antik.ray

    robot = antik.Robot.builtin("ur5")
    base = rz(1.2)
    base[:3, 3] = (0.3, 0.3, 0.0)
    T = tasks_from(robot, base, 20, 9)
    kw = dict(region=(0.0, 0.6, 0.0, 0.6), step=0.15, yaw_steps=4, confirm=9, map=ur5_map,
              backend="cpu")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        got = antik.ray.place("ur5", T, parts=3, **kw)
    finally:
        ray.shutdown()
    whole = antik.place(robot, T, **kw)
    for k in ("score", "candidates", "confirmed", "reached"):
        assert np.array_equal(got[k], whole[k]), k
    assert np.array_equal(got["q"], whole["q"], equal_nan=True)
