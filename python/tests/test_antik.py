"""antik's Python package: round trips, shapes and dtypes, errors, GIL release,
agreement with the command line."""
import csv
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import antik

ROOT = Path(__file__).resolve().parents[2]


def random_q(robot, n, seed):
    rng = np.random.default_rng(seed)
    lim = robot.limits
    return lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((n, robot.n))


def rot_angle(a, b):
    r = a[..., :3, :3].swapaxes(-1, -2) @ b[..., :3, :3]
    c = (np.trace(r, axis1=-2, axis2=-1) - 1) / 2
    return np.arccos(np.clip(c, -1, 1))


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "lwr4", "urdf"])
def test_round_trip(name):
    if name == "urdf":
        robot = antik.Robot.from_urdf(ROOT / "data/robots/puma560.urdf", "link0", "tool")
    else:
        robot = antik.Robot.builtin(name)
    q = random_q(robot, 200, 1)
    T = robot.fk(q)
    assert T.shape == (200, 4, 4)
    out = antik.Solver(robot, backend="cpu").solve(T)
    assert out.q.shape == (200, 1, robot.n)
    assert out.converged.all(), f"{name}: {(~out.converged).sum()} not converged"
    back = robot.fk(out.q[:, 0])
    assert np.linalg.norm(back[:, :3, 3] - T[:, :3, 3], axis=1).max() <= 1e-5
    # The angle from arccos loses precision near 0; 1e-3 rad is far above its noise.
    assert rot_angle(back, T).max() < 1e-3
    lim = robot.limits
    assert ((out.q[:, 0] >= lim[:, 0]) & (out.q[:, 0] <= lim[:, 1])).all()


def test_shapes_dtypes_and_several_solutions():
    robot = antik.Robot.builtin("puma560")
    T = robot.fk(random_q(robot, 30, 2))
    s = antik.Solver(robot, backend="cpu", solutions=4)
    a = s.solve(T)
    b = s.solve(T[:, :3, :].astype(np.float32))
    assert a.q.shape == (30, 4, 6) and a.converged.shape == (30, 4)
    assert a.pos_err.shape == (30, 4) and a.iterations.shape == (30,)
    assert len(a.status) == 30 and all(st == "ok" for st in a.status)
    assert b.success.all()
    # Absent solutions are NaN, present ones converged.
    present = ~np.isnan(a.q).any(axis=2)
    assert (present == a.converged).all()
    assert present.sum(axis=1).mean() >= 2.5  # most PUMA poses have several branches in limits
    # x y z qw qx qy qz
    m = T[:, :3, :3]
    w = np.sqrt(np.maximum(0, 1 + m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2])) / 2
    quat = np.stack([T[:, 0, 3], T[:, 1, 3], T[:, 2, 3], w,
                     (m[:, 2, 1] - m[:, 1, 2]) / (4 * w), (m[:, 0, 2] - m[:, 2, 0]) / (4 * w),
                     (m[:, 1, 0] - m[:, 0, 1]) / (4 * w)], axis=1)
    c = antik.Solver(robot, backend="cpu").solve(quat)
    assert c.success.all()
    # One joint vector gives one 4x4 matrix.
    assert robot.fk(np.zeros(6)).shape == (4, 4)


def test_bad_input_raises_naming_the_row_or_file(tmp_path):
    robot = antik.Robot.builtin("puma560")
    s = antik.Solver(robot, backend="cpu")
    T = robot.fk(random_q(robot, 3, 3))
    with pytest.raises(ValueError, match="shape"):
        s.solve(T[:, :2, :])
    with pytest.raises(ValueError, match="float"):
        s.solve(T.astype(np.int64))
    bad = T.copy()
    bad[1, 0, 3] = np.nan
    with pytest.raises(ValueError, match="row 1"):
        s.solve(bad)
    skew = T.copy()
    skew[2, :3, 0] *= 2
    with pytest.raises(ValueError, match="row 2"):
        s.solve(skew)
    with pytest.raises(ValueError, match="quaternion"):
        s.solve(np.array([[0, 0, 1, 0.5, 0, 0, 0]], dtype=float))
    with pytest.raises(ValueError, match="shape"):
        robot.fk(np.zeros(5))
    with pytest.raises(ValueError):
        robot.fk(np.full(6, np.nan))
    with pytest.raises(FileNotFoundError):
        antik.Robot.from_urdf(tmp_path / "missing.urdf")
    bad_toml = tmp_path / "r.toml"
    bad_toml.write_text('name = "x"\nconvention = "standard"\n[[joint]]\nd = 1e308\na = 0.0\nalpha = 0.0\n')
    with pytest.raises(ValueError, match="`d`"):
        antik.Robot.from_toml(bad_toml)
    with pytest.raises(ValueError, match="unknown robot"):
        antik.Robot.builtin("puma650")
    with pytest.raises(ValueError, match="solutions"):
        antik.Solver(robot, solutions=0)
    with pytest.raises(ValueError, match="limits"):
        antik.Solver(robot, fix={1: 9.0})
    with pytest.raises(ValueError, match="backend"):
        antik.Solver(robot, backend="tpu")


def test_the_gil_is_released_while_solving():
    robot = antik.Robot.builtin("panda")
    T = robot.fk(random_q(robot, 6000, 4))
    s = antik.Solver(robot, backend="cpu")
    results = {}

    def work(key, part):
        results[key] = s.solve(part, first_row=0 if key == "a" else 3000)

    threads = [threading.Thread(target=work, args=("a", T[:3000])),
               threading.Thread(target=work, args=("b", T[3000:]))]
    ticks = 0
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        ticks += 1  # the main thread runs Python while the solves work
        time.sleep(0.001)
    assert ticks > 5, f"the main thread ran only {ticks} times in {time.perf_counter() - t0:.2f} s"
    whole = s.solve(T)
    assert np.array_equal(np.concatenate([results["a"].q, results["b"].q]), whole.q, equal_nan=True)


def antik_binary():
    for p in (ROOT / "target/release/antik", ROOT / "target/debug/antik"):
        if p.exists():
            return p
    return None


def test_agrees_with_the_command_line(tmp_path):
    exe = antik_binary()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("no antik binary: run cargo build first")
        pytest.skip("no antik binary (cargo build)")
    robot = antik.Robot.builtin("puma560")
    poses = tmp_path / "p.csv"
    out = tmp_path / "s.csv"
    subprocess.run([str(exe), "sample", "--robot", "puma560", "--poses", "300", "--seed", "5",
                    "--out", str(poses)], check=True)
    subprocess.run([str(exe), "solve", "--robot", "puma560", "--poses", str(poses), "--out", str(out),
                    "--backend", "cpu", "--quiet"], check=True)
    with open(poses) as f:
        rows = list(csv.DictReader(f))
    quat = np.array([[float(r[c]) for c in ("x", "y", "z", "qw", "qx", "qy", "qz")] for r in rows])
    py = antik.Solver(robot, backend="cpu").solve(quat)
    with open(out) as f:
        cli = np.array([[float(r[f"q{k}"]) for k in range(1, 7)] for r in csv.DictReader(f)])
    assert py.success.all()
    # Same poses, same rows, same seed: the same answers to the last bit, up to the
    # quaternion-to-matrix conversion (numpy here, Rust there), so compare closely.
    assert np.abs(py.q[:, 0] - cli).max() < 1e-9


def test_seeds_and_closest():
    # q0 near a known solution: prefer="closest" returns that solution's branch;
    # bad seeds raise ValueError.
    robot = antik.Robot.builtin("ur5")
    q = random_q(robot, 100, 7)
    T = robot.fk(q)
    rng = np.random.default_rng(3)
    lim = robot.limits
    q0 = np.clip(q + rng.uniform(-0.2, 0.2, q.shape), lim[:, 0], lim[:, 1])
    out = antik.Solver(robot, backend="cpu", prefer="closest").solve(T, q0=q0)
    assert out.converged[:, 0].all()
    near = np.abs(out.q[:, 0, :] - q).max(axis=1) < 0.2
    assert near.sum() >= 99, near.sum()
    # One seed for every pose broadcasts.
    one = antik.Solver(robot, backend="cpu").solve(T[:3], q0=q[0])
    assert one.converged.all()
    with pytest.raises(ValueError, match="q0"):
        antik.Solver(robot, backend="cpu").solve(T, q0=q0[:5])
    bad = q0.copy()
    bad[4, 2] = np.nan
    with pytest.raises(ValueError, match="row 4"):
        antik.Solver(robot, backend="cpu").solve(T, q0=bad)
    # A seed outside the limits is a start, clamped into them: solved.
    out_of = q0.copy()
    out_of[2, 0] = 100.0
    clamped = antik.Solver(robot, backend="cpu").solve(T, q0=out_of)
    assert clamped.converged[:, 0].all()
    with pytest.raises(ValueError, match="prefer"):
        antik.Solver(robot, backend="cpu", prefer="nearest")


def test_partial_poses():
    # Position only: positions from FK with random orientations the arm need not
    # reach; every one converges, its position checked again by fk.
    robot = antik.Robot.builtin("panda")
    q = random_q(robot, 60, 11)
    T = robot.fk(q)
    rng = np.random.default_rng(5)
    quat = rng.normal(size=(60, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    poses = np.concatenate([T[:, :3, 3], quat], axis=1)
    out = antik.Solver(robot, backend="cpu", position_only=True).solve(poses)
    assert out.converged[:, 0].all()
    got = robot.fk(out.q[:, 0, :])
    assert np.abs(got[:, :3, 3] - T[:, :3, 3]).max() < 1.8e-5
    assert (out.rot_err[:, 0] == 0).all()
    # Position and tool axis with the wrist roll held (five joints).
    puma = antik.Robot.builtin("puma560")
    qp = random_q(puma, 60, 2)
    Tp = puma.fk(qp)
    inf = float("inf")
    s = antik.Solver(puma, backend="cpu", fix={6: 0.3}, tol=(1e-5, 1e-5, 1e-5, 1e-4, 1e-4, inf))
    r = s.solve(Tp)
    assert r.converged[:, 0].all()
    z = puma.fk(r.q[:, 0, :])[:, :3, 2]
    assert (np.einsum("ij,ij->i", z, Tp[:, :3, 2]) > np.cos(1.5e-4)).all()
    with pytest.raises(ValueError, match="all six axes are free"):
        antik.Solver(puma, tol=(inf,) * 6)
    with pytest.raises(ValueError, match="six values"):
        antik.Solver(puma, tol=(1e-5, 1e-5))
    with pytest.raises(ValueError, match="position_only"):
        antik.Solver(puma, tol=(1e-5,) * 6, position_only=True)


def test_all_solutions():
    # solutions="all": every returned solution reaches the pose, they are distinct,
    # and the branch the pose was made from is among them.
    robot = antik.Robot.builtin("puma560")
    q = random_q(robot, 40, 21)
    T = robot.fk(q)
    out = antik.Solver(robot, backend="cpu", solutions="all").solve(T)
    counts = out.converged.sum(axis=1)
    assert out.q.shape == (40, counts.max(), 6), "K: the most solutions of one pose"
    assert (counts >= 2).mean() > 0.8, counts
    two_pi = 2 * np.pi
    own = 0
    for p in range(40):
        sols = out.q[p, out.converged[p]]
        F = robot.fk(sols)
        assert np.abs(F[:, :3, 3] - T[p, :3, 3]).max() < 1e-5
        d = np.abs((sols[:, None, :] - sols[None, :, :] + np.pi) % two_pi - np.pi).max(axis=2)
        assert (d[~np.eye(len(sols), dtype=bool)] > 1e-3).all(), "distinct"
        own += (np.abs((sols - q[p] + np.pi) % two_pi - np.pi).max(axis=1) < 0.05).any()
    assert own >= 39, own
    with pytest.raises(ValueError, match="solutions"):
        antik.Solver(robot, solutions="many")


def test_budget():
    robot = antik.Robot.builtin("panda")
    T = robot.fk(random_q(robot, 30, 4))
    out = antik.Solver(robot, backend="cpu", prefer="margin", budget_ms=0.5).solve(T)
    assert out.converged[:, 0].all()
    with pytest.raises(ValueError, match="budget_ms"):
        antik.Solver(robot, budget_ms=0)


def test_solve_trajectory():
    # A smooth circle of the tool: every pose converges, no branch change, and every
    # joint step is small (the path's own steps are under 1 mm).
    robot = antik.Robot.builtin("ur5")
    lim = robot.limits
    q0 = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * (0.25 + 0.5 * np.random.default_rng(3).random(robot.n))
    T0 = robot.fk(q0)
    th = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    T = np.repeat(T0[None], 400, axis=0)
    T[:, 0, 3] += 0.05 * (np.cos(th) - 1)
    T[:, 1, 3] += 0.05 * np.sin(th)
    out = antik.Solver(robot, backend="cpu").solve_trajectory(T, q0=q0)
    assert out.converged[:, 0].all()
    assert "branch-change" not in out.status
    assert np.isnan(out.max_step[0]) and (out.max_step[1:] < 0.05).all(), out.max_step.max()
    assert np.abs(out.q[0, 0] - q0).max() < 1e-3, "the first pose starts at q0"
    with pytest.raises(ValueError, match="q0"):
        antik.Solver(robot).solve_trajectory(T, q0=q0[:3])


def test_one_path_one_answer_everywhere(tmp_path):
    # A path with an unreachable pose in the middle: Python, the command line (and,
    # in the Rust tests, the library) give identical answers; the pose after the gap
    # is seeded by and measured from the last converged pose.
    exe = antik_binary()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("no antik binary: run cargo build first")
        pytest.skip("no antik binary (cargo build)")
    robot = antik.Robot.builtin("puma560")
    T0 = robot.fk(np.array([0.3, 0.8, -2.6, 0.4, 0.6, 0.2]))
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    T = np.repeat(T0[None], 40, axis=0)
    T[:, 0, 3] += 0.03 * (np.cos(th) - 1)
    T[:, 1, 3] += 0.03 * np.sin(th)
    T[20, 0, 3] += 5.0
    poses, out = tmp_path / "path.npy", tmp_path / "path.csv"
    np.save(poses, T)
    subprocess.run([str(exe), "solve", "--robot", "puma560", "--poses", str(poses), "--out", str(out),
                    "--backend", "cpu", "--quiet", "--trajectory"], check=True)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    py = antik.Solver(robot, backend="cpu").solve_trajectory(T)
    assert [r["status"] for r in rows] == py.status
    cli_q = np.array([[float(r[f"q{k}"]) for k in range(1, 7)] for r in rows])
    assert np.array_equal(cli_q, py.q[:, 0]), "the same answers to the last bit"
    cli_step = np.array([float(r["max_step"]) if r["max_step"] else np.nan for r in rows])
    assert np.array_equal(cli_step, py.max_step, equal_nan=True)
    assert py.status[20] == "no-solution" and np.isnan(py.max_step[20])
    assert py.status[21] == "ok" and py.max_step[21] < 0.1


def test_empty_batches_and_checked_rows():
    robot = antik.Robot.builtin("puma560")
    solver = antik.Solver(robot, backend="cpu")
    for shape in [(0, 4, 4), (0, 3, 4), (0, 7)]:
        out = solver.solve(np.zeros(shape))
        assert len(out) == 0 and out.q.shape == (0, 1, 6)
    T = robot.fk(random_q(robot, 2, 1))
    for rows in ([-1, 0], [np.nan, 1.5], [0.5, 1], ["a", "b"]):
        with pytest.raises(ValueError, match="rows"):
            solver.solve(T, rows=rows)
    assert solver.solve(T, rows=np.array([7, 3], dtype=np.uint64)).success.all()
    for bad in (-1.0, 0.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="max-step"):
            solver.solve_trajectory(T, max_step=bad)


def test_collision_aware_solutions(tmp_path):
    # The UR5 among boxes on a table: the CLI samples collision-free poses; the
    # Python solver with the same sphere and world files answers them collision-free,
    # and its clearances agree with the command line's.
    exe = antik_binary()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("no antik binary: run cargo build first")
        pytest.skip("no antik binary (cargo build)")
    spheres = ROOT / "data/robots/ur5_spheres.yml"
    world = ROOT / "data/worlds/table_boxes.yml"
    scene = ["--spheres", str(spheres), "--world", str(world)]
    poses = tmp_path / "p.csv"
    subprocess.run([str(exe), "sample", "--robot", "ur5", "--poses", "100", "--seed", "9",
                    "--out", str(poses)] + scene, check=True)
    with open(poses) as f:
        quat = np.array([[float(r[c]) for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
                         for r in csv.DictReader(f)])
    robot = antik.Robot.builtin("ur5")
    plain = antik.Solver(robot, backend="cpu").solve(quat)
    assert plain.clearance is None
    r = antik.Solver(robot, backend="cpu", spheres=spheres, world=world).solve(quat)
    assert r.clearance.shape == (100, 1)
    assert r.success.mean() >= 0.95
    ok = r.converged[:, 0]
    assert (r.clearance[ok, 0] >= 0).all()
    # The command line's clearance of the Python answers.
    joints = tmp_path / "q.csv"
    np.savetxt(joints, r.q[:, 0], delimiter=",", header=",".join(f"q{k}" for k in range(1, 7)),
               comments="")
    out = subprocess.run([str(exe), "clearance", "--robot", "ur5", "--joints", str(joints)] + scene,
                         check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(out.splitlines()))
    cli = np.array([float(x["clearance"]) for x in rows])
    assert np.abs(cli - r.clearance[:, 0]).max() < 1e-9
    assert all(x["collision_free"] == "true" for x, c in zip(rows, ok) if c)
    # Without the collision model some of the plain answers collide.
    np.savetxt(joints, plain.q[:, 0], delimiter=",", header=",".join(f"q{k}" for k in range(1, 7)),
               comments="")
    out = subprocess.run([str(exe), "clearance", "--robot", "ur5", "--joints", str(joints)] + scene,
                         check=True, capture_output=True, text=True).stdout
    assert sum(x["collision_free"] == "false" for x in csv.DictReader(out.splitlines())) >= 10
    # A bad sphere file raises, naming it and the field.
    bad = tmp_path / "bad.yml"
    bad.write_text("collision_spheres:\n  elbow: [{center: [0, 0, 0], radius: 0.1}]\n")
    with pytest.raises(ValueError, match="bad.yml.*elbow"):
        antik.Solver(robot, backend="cpu", spheres=bad)
    with pytest.raises(ValueError, match="spheres"):
        antik.Solver(robot, backend="cpu", world=world)


def test_plan_path_against_the_command_line_and_greedy(tmp_path):
    # A PUMA path through an unreachable pose: the plan has no more jumps than the
    # greedy trajectory, matches `antik path` to the last bit, splits at the gap,
    # and every chosen row meets its pose inside the limits.
    robot = antik.Robot.builtin("puma560")
    T0 = robot.fk(np.array([0.3, 0.8, -2.6, 0.4, 0.6, 0.2]))
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    T = np.repeat(T0[None], 40, axis=0)
    T[:, 0, 3] += 0.2 * (np.cos(th) - 1)
    T[:, 2, 3] += 0.2 * np.sin(th)
    T[20, 0, 3] += 5.0
    solver = antik.Solver(robot, backend="cpu", solutions="all")
    plan = solver.plan_path(T)
    assert plan["segment"][20] == -1 and np.isnan(plan["q"][20]).all()
    ok = ~np.isnan(plan["q"][:, 0])
    F = robot.fk(plan["q"][ok])
    assert np.abs(F[:, :3, 3] - T[ok][:, :3, 3]).max() < 1e-5
    lim = robot.limits
    assert ((plan["q"][ok] >= lim[:, 0]) & (plan["q"][ok] <= lim[:, 1])).all()
    greedy = antik.Solver(robot, backend="cpu").solve_trajectory(T)
    greedy_jumps = int(np.nansum(greedy.max_step > 0.5))
    assert plan["jumps"] <= greedy_jumps, (plan["jumps"], greedy_jumps)
    exe = antik_binary()
    if exe is not None:
        poses, out = tmp_path / "path.npy", tmp_path / "plan.csv"
        np.save(poses, T)
        subprocess.run([str(exe), "path", "--robot", "puma560", "--poses", str(poses), "--out",
                        str(out)], check=True, capture_output=True)
        with open(out) as f:
            rows = list(csv.DictReader(f))
        cli_q = np.array([[float(r[f"q{k}"]) for k in range(1, 7)] for r in rows])
        assert np.array_equal(cli_q, plan["q"], equal_nan=True)
    with pytest.raises(ValueError, match="max_step"):
        solver.plan_path(T, max_step=0)
    with pytest.raises(ValueError, match="weights"):
        solver.plan_path(T, cost="weighted", weights=[1.0, 2.0])
    with pytest.raises(ValueError, match="cost"):
        solver.plan_path(T, cost="l3")
    with pytest.raises(ValueError, match="edge_check"):
        solver.plan_path(T, edge_check=0.05)
    with pytest.raises(ValueError, match="free_axis"):
        solver.plan_path(T, free_axis="w")
    # A margin weight: the same jumps, no shorter a path, a margin sum no lower,
    # and the reported state cost is that sum (1 - 2 x margin a waypoint) x weight.
    kept = solver.plan_path(T, state_cost={"margin": 2.0})
    assert kept["jumps"] == plan["jumps"] and kept["cost"] >= plan["cost"] - 1e-9
    assert plan["state_cost"] == 0.0

    def margins(q):
        q = q[~np.isnan(q[:, 0])]
        frac = np.minimum(q - lim[:, 0], lim[:, 1] - q) / (lim[:, 1] - lim[:, 0])
        return float(np.sum(1.0 - 2.0 * frac.min(axis=1)))
    assert abs(kept["state_cost"] - 2.0 * margins(kept["q"])) < 1e-9
    assert margins(kept["q"]) <= margins(plan["q"]) + 1e-9
    with pytest.raises(ValueError, match="state_cost"):
        solver.plan_path(T, state_cost={"reach": 1.0})
    with pytest.raises(ValueError, match="clearance"):
        solver.plan_path(T, state_cost={"clearance": 1.0})
    with pytest.raises(ValueError, match="margin"):
        solver.plan_path(T, state_cost={"margin": -1.0})
    with pytest.raises(ValueError, match="smooth"):
        solver.plan_path(T, smooth=-1)
    with pytest.raises(ValueError, match="resample"):
        solver.plan_path(T, resample=0)


def test_solve_path_is_the_former_name_of_solve_trajectory():
    robot = antik.Robot.builtin("puma560")
    T = robot.fk(np.array([[0.1, -0.4, 0.3, 0.2, 0.5, -0.1], [0.12, -0.38, 0.3, 0.2, 0.5, -0.1]]))
    solver = antik.Solver(robot, backend="cpu")
    with pytest.warns(DeprecationWarning, match="solve_trajectory"):
        old = solver.solve_path(T)
    new = solver.solve_trajectory(T)
    assert np.array_equal(old.q, new.q, equal_nan=True)
    assert np.array_equal(old.max_step, new.max_step, equal_nan=True)


def test_robot_sample_is_antik_sample():
    # The library's sampler: the same seed gives antik sample's poses, each the FK of
    # its joints, inside the limits; near_limit and fix as the command line's.
    robot = antik.Robot.builtin("ur5")
    poses, q = robot.sample(50, seed=5)
    assert poses.shape == (50, 7) and q.shape == (50, 6)
    lim = robot.limits
    assert ((q >= lim[:, 0]) & (q <= lim[:, 1])).all()
    T = robot.fk(q)
    assert np.allclose(T[:, :3, 3], poses[:, :3], atol=1e-12)
    assert np.allclose(np.linalg.norm(poses[:, 3:], axis=1), 1.0)
    again, _ = robot.sample(50, seed=5)
    assert np.array_equal(poses, again)
    out = antik.Solver(robot, backend="cpu").solve(poses)
    assert out.converged[:, 0].all()
    cli = Path(__file__).resolve().parents[2] / "target" / "release" / "antik"
    if cli.exists():
        text = subprocess.run([str(cli), "sample", "--robot", "ur5", "--poses", "50", "--seed", "5",
                               "--out", "-"], capture_output=True, text=True, check=True).stdout
        rows = list(csv.DictReader(text.splitlines()))
        got = np.array([[float(r[k]) for k in ("x", "y", "z", "qw", "qx", "qy", "qz")] for r in rows])
        assert np.array_equal(got, poses)
    _, held = robot.sample(20, seed=1, fix={6: 0.25})
    assert (held[:, 5] == 0.25).all()
    _, near = robot.sample(20, seed=1, near_limit=1)
    span = lim[:, 1] - lim[:, 0]
    edge = np.minimum(near - lim[:, 0], lim[:, 1] - near) <= 0.005 * span + 1e-12
    assert edge.any(axis=1).all()
    far, _ = robot.sample(20, seed=1, unreachable=True)
    assert not antik.Solver(robot, backend="cpu").solve(far).converged.any()
    with pytest.raises(ValueError, match="near-limit"):
        robot.sample(5, near_limit=7)
    with pytest.raises(ValueError, match="count"):
        robot.sample(-1)


def test_a_tool_frame_moves_what_is_solved():
    # FK with the tool is FK of the tip composed with the tool's pose; poses of the
    # tool frame are solved; a link before the last joint is refused by name.
    robot = antik.Robot.builtin("ur5")
    c, s = np.cos(0.4), np.sin(0.4)
    tool = robot.with_tool("tool", [0.01, -0.02, 0.12, c, 0.0, 0.0, s])
    q = np.array([0.1, -0.7, 0.9, 0.3, 0.5, -0.4])
    T = np.eye(4)
    T[:3, :3] = [[np.cos(0.8), -np.sin(0.8), 0], [np.sin(0.8), np.cos(0.8), 0], [0, 0, 1]]
    T[:3, 3] = [0.01, -0.02, 0.12]
    assert np.allclose(tool.fk(q), robot.fk(q) @ T, atol=1e-12)
    poses, _ = tool.sample(30, seed=2)
    out = antik.Solver(tool, backend="cpu").solve(poses)
    assert out.success.all()
    assert np.allclose(tool.fk(out.q[:, 0])[:, :3, 3], poses[:, :3], atol=1e-5)
    with pytest.raises(ValueError, match="tool link3"):
        robot.with_tool("link3", [0, 0, 0, 1, 0, 0, 0])
    with pytest.raises(ValueError, match="7 values"):
        robot.with_tool("tool", [0, 0, 0])
