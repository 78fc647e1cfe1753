"""Every branch (`solutions="all"`) against an analytic reference from outside
antik: IK-Geo (the subproblem IK solver, package `ik_geo`), all solutions of each
pose, kept where they lie inside antik's joint limits."""
import numpy as np
import pytest

import antik

ik_geo = pytest.importorskip("ik_geo")

MERGE = 1e-2  # branches are counted at 0.01 rad


def screws(robot):
    """The chain's product of exponentials at zero, from its FK alone (central
    differences): unit axes h (6, 3), a point o on each axis (6, 3), and the tool
    pose at zero (4, 4)."""
    n, eps = robot.n, 1e-6
    t0 = robot.fk(np.zeros(n))
    h, o = [], []
    for k in range(n):
        d = np.zeros(n)
        d[k] = eps
        a, b = robot.fk(d), robot.fk(-d)
        dr = (a[:3, :3] - b[:3, :3]) / (2 * eps) @ t0[:3, :3].T
        w = np.array([dr[2, 1], dr[0, 2], dr[1, 0]])
        v = (a[:3, 3] - b[:3, 3]) / (2 * eps)
        w /= np.linalg.norm(w)
        h.append(w)
        o.append(t0[:3, 3] + np.cross(w, v))
    return np.array(h), np.array(o), t0


def common_point(h, o):
    """The least-squares point of the lines (o_k, h_k)."""
    a = sum(np.eye(3) - np.outer(v, v) for v in h)
    b = sum((np.eye(3) - np.outer(v, v)) @ p for v, p in zip(h, o))
    return np.linalg.solve(a, b)


def ik_geo_robot(robot, kind):
    h, o, t0 = screws(robot)
    if kind == "spherical":
        o[3] = o[4] = o[5] = common_point(h[3:], o[3:])
        make = ik_geo.Robot.spherical_two_parallel
    else:
        o[4] = o[5] = common_point(h[4:], o[4:])
        make = ik_geo.Robot.three_parallel_two_intersecting
    pts = [o[0]] + [o[k] - o[k - 1] for k in range(1, 6)] + [t0[:3, 3] - o[5]]
    return make(h.tolist(), [p.tolist() for p in pts]), t0


def wrapped_into(q, lim):
    """q moved by multiples of 2π into the limits, or None."""
    out = np.array(q, dtype=float)
    for k, (lo, hi) in enumerate(lim):
        v = lo + np.mod(out[k] - lo, 2 * np.pi)
        if v > hi:
            return None
        out[k] = v
    return out


def distance(a, b):
    d = np.mod(a - b, 2 * np.pi)
    return np.max(np.minimum(d, 2 * np.pi - d))


def reference(geo, t0, robot, target):
    """IK-Geo's exact in-limit branches of a target, merged at MERGE."""
    # ik_geo's Python binding takes and returns rotations as lists of columns.
    r = (target[:3, :3] @ t0[:3, :3].T).T
    out = []
    for q, ls in geo.get_ik(r.tolist(), target[:3, 3].tolist()):
        if ls:
            continue
        q = wrapped_into(q, robot.limits)
        if q is None:
            continue
        err = np.abs(robot.fk(q) - target).max()
        if err < 1e-8 and all(distance(q, p) > MERGE for p in out):
            out.append(q)
    return out


@pytest.mark.parametrize("name,kind", [("ur5", "parallel"), ("puma560", "spherical"),
                                       ("irb140", "spherical"), ("kr5", "spherical")])
def test_every_analytic_branch_once(name, kind):
    robot = antik.Robot.builtin(name)
    geo, t0 = ik_geo_robot(robot, kind)
    rng = np.random.default_rng(7)
    lim = robot.limits
    qs = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((300, robot.n))
    targets = robot.fk(qs)
    res = antik.Solver(robot, backend="cpu", solutions="all").solve(targets)
    known = hit = extra = 0
    for p, t in enumerate(targets):
        refs = reference(geo, t0, robot, t)
        assert refs, f"{name} pose {p}: IK-Geo finds its own sampled joints"
        got = [res.q[p, k] for k in range(res.q.shape[1]) if res.converged[p, k]]
        known += len(refs)
        hit += sum(any(distance(r, g) <= MERGE for g in got) for r in refs)
        extra += sum(all(distance(r, g) > MERGE for r in refs) for g in got)
        assert len(got) <= len(refs), f"{name} pose {p}: {len(got)} solutions, {len(refs)} branches"
        for g in got:
            assert np.abs(robot.fk(g) - t).max() < 1e-9, "polished to the floor"
        labels = [res.branch[p, k] for k in range(len(got))]
        sig = res.sigma_min[p, :len(got)]
        if np.all(sig > 0.05):
            assert len(set(labels)) == len(labels), f"{name} pose {p}: {labels}"
    assert extra == 0, f"{name}: {extra} solutions that are no analytic branch"
    assert hit / known >= 0.999, f"{name}: recall {hit}/{known}"


def test_branch_search_off_gives_no_labels():
    robot = antik.Robot.builtin("panda")
    res = antik.Solver(robot, backend="cpu", solutions="all", max_iter=2).solve(
        robot.fk(np.zeros((1, robot.n)) + 0.3))
    assert res.branch is None and res.sigma_min is None, "a 7R arm has no finite branch set"
