"""The fourth round's hostile probe, in Python: plan_path's options checked before
the binding (no OverflowError, no empty plan), memory bounded with MemoryError,
seeds outside the limits clamped (as MoveIt's current state sits there), the
messages of place naming place."""
import numpy as np
import pytest

import antik


def sweep(robot, n=12):
    qs = [[-0.5 + k / (n - 1), -1.2, 1.2, -1.5, -1.5, 0.3] for k in range(n)]
    return robot.fk(np.array(qs))


def test_plan_path_options_are_checked_with_a_value_error():
    robot = antik.Robot.builtin("ur5")
    solver = antik.Solver(robot, solutions="all")
    poses = sweep(robot)
    with pytest.raises(ValueError, match="free_range"):
        solver.plan_path(poses, free_axis="z", free_range=(-1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="smooth"):
        solver.plan_path(poses, smooth=2**70)
    with pytest.raises(ValueError, match="state_cost margin"):
        solver.plan_path(poses, state_cost={"margin": 1e308})
    with pytest.raises(ValueError, match="free_range"):
        solver.plan_path(poses, free_axis="z", free_range=(-1e308, 1e308), free_step=1e308)
    with pytest.raises(ValueError, match="no waypoints"):
        solver.plan_path(poses[:0])
    with pytest.raises(MemoryError, match="max_memory"):
        solver.plan_path(poses, max_memory=1)
    plan = solver.plan_path(poses)
    assert plan["q"].shape == (12, 6) and np.isfinite(plan["q"]).all()


def test_a_seed_a_hair_outside_a_limit_is_a_start():
    robot = antik.Robot.builtin("panda")
    q = robot.limits.mean(axis=1)
    T = robot.fk(q[None, :])
    seed = q.copy()
    seed[3] = robot.limits[3, 1] + 1e-9
    out = antik.Solver(robot, prefer="closest").solve(T, q0=seed)
    assert out.converged[0, 0]
    lo, hi = robot.limits[:, 0], robot.limits[:, 1]
    assert ((out.q[0, 0] >= lo) & (out.q[0, 0] <= hi)).all()
    seed[3] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        antik.Solver(robot, prefer="closest").solve(T, q0=seed)


def test_a_damaged_map_given_to_place_is_named_as_place_s():
    robot = antik.Robot.builtin("ur5")
    m = antik.reach(robot, resolution=0.3, orientations=6)
    m["manipulability"] = -np.abs(m["manipulability"]) - 1.0
    tasks = sweep(robot, 4)
    with pytest.raises(ValueError) as e:
        antik.place(robot, tasks, map=m, region=(-0.2, 0.2, -0.2, 0.2))
    assert "merge_reach" not in str(e.value) and "manipulability" in str(e.value)


def test_the_stubs_name_every_public_function_class_and_method():
    import ast
    import pathlib
    stub = ast.parse((pathlib.Path(antik.__file__).parent / "__init__.pyi").read_text())
    top = {n.name for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    missing = [n for n in antik.__all__ if n not in top and n != "BUILTINS"]
    assert not missing, missing
    solver = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == "Solver")
    methods = {f.name for f in solver.body if isinstance(f, ast.FunctionDef)}
    public = {m for m in dir(antik.Solver) if not m.startswith("_")}
    assert public <= methods, sorted(public - methods)
    init = next(f for f in solver.body if isinstance(f, ast.FunctionDef) and f.name == "__init__")
    import inspect
    taken = set(inspect.signature(antik.Solver.__init__).parameters) - {"self"}
    stubbed = {a.arg for a in init.args.args + init.args.kwonlyargs} - {"self"}
    assert taken <= stubbed, sorted(taken - stubbed)
