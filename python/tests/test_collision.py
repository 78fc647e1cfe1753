"""Collision-aware IK checked by a computation that uses none of antik's code: the
published DH tables, the bundled sphere and world files read here, and the
clearance (sphere–box, sphere–half-space, sphere–sphere distances minus radii) in
numpy."""
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import antik

ROOT = Path(__file__).resolve().parents[2]

# (d, a, alpha) a row; the UR5 in standard DH, the Panda in modified DH with its
# 0.107 m flange (Universal Robots' and Franka Emika's published tables).
DH = {
    "ur5": ("standard", [(0.089159, 0, np.pi / 2), (0, -0.425, 0), (0, -0.39225, 0),
                         (0.10915, 0, np.pi / 2), (0.09465, 0, -np.pi / 2), (0.0823, 0, 0)], 0.0),
    "panda": ("modified", [(0.333, 0, 0), (0, 0, -np.pi / 2), (0.316, 0, np.pi / 2),
                           (0, 0.0825, np.pi / 2), (0.384, -0.0825, -np.pi / 2),
                           (0, 0, np.pi / 2), (0, 0.088, np.pi / 2)], 0.107),
}


def rz(t):
    c, s = np.cos(t), np.sin(t)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def rx(t):
    c, s = np.cos(t), np.sin(t)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def tr(x, y, z):
    m = np.eye(4)
    m[:3, 3] = [x, y, z]
    return m


def link_frames(robot, q):
    """base, link1..linkn (DH frame k), tool: the links of a DH robot's sphere file."""
    conv, rows, flange = DH[robot]
    frames = {"base": np.eye(4)}
    t = np.eye(4)
    for k, ((d, a, alpha), qk) in enumerate(zip(rows, q), 1):
        if conv == "standard":
            t = t @ rz(qk) @ tr(0, 0, d) @ tr(a, 0, 0) @ rx(alpha)
        else:
            t = t @ rx(alpha) @ tr(a, 0, 0) @ rz(qk) @ tr(0, 0, d)
        frames[f"link{k}"] = t
    frames["tool"] = t @ tr(0, 0, flange)
    return frames


def read_spheres(path):
    """The sphere file as written by `antik spheres`: [(link, centre, radius)], and the
    ignored link pairs."""
    spheres, ignore, section, link = [], set(), None, None
    for line in Path(path).read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        if not line.startswith(" "):
            section = line.rstrip(":")
            continue
        if section == "collision_spheres":
            if m := re.match(r"  (\w+):$", line):
                link = m[1]
            elif m := re.match(r"\s+- center: \[(.*)\]", line):
                centre = [float(v) for v in m[1].split(",")]
            elif m := re.match(r"\s+radius: (.*)", line):
                spheres.append((link, np.array(centre), float(m[1])))
        elif section == "self_collision_ignore":
            m = re.match(r"  (\w+): \[(.*)\]", line)
            for other in m[2].split(","):
                ignore.add(frozenset((m[1], other.strip())))
    return spheres, ignore


def quat_matrix(w, x, y, z):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def read_world(path):
    """Cuboids and half-spaces of a bundled world file, as distance functions."""
    shapes, section = [], None
    for line in Path(path).read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        if not line.startswith(" "):
            section = line.rstrip(":")
            continue
        nums = {k: np.array([float(x) for x in v.split(",")])
                for k, v in re.findall(r"(\w+): \[([^\]]*)\]", line)}
        if section == "cuboid":
            half, pose = nums["dims"] / 2, nums["pose"]
            r = quat_matrix(*pose[3:] / np.linalg.norm(pose[3:]))

            def box(p, half=half, c=pose[:3], r=r):
                d = np.abs(r.T @ (p - c)) - half
                return np.linalg.norm(np.maximum(d, 0)) + min(d.max(), 0)
            shapes.append(box)
        elif section == "halfspace":
            n = nums["normal"] / np.linalg.norm(nums["normal"])
            shapes.append(lambda p, n=n, o=nums["point"]: float(n @ (p - o)))
        else:
            raise ValueError(f"{path}: {section} is not read by this test")
    return shapes


def clearance(robot, spheres, ignore, world, q):
    """(clearance, collision-free) of joints q: every sphere against the world, the
    base's too (its distance no joint changes, but it counts), and against the
    spheres of the links it may collide with."""
    f = link_frames(robot, q)
    centres = [(f[l] @ np.append(c, 1))[:3] for l, c, _ in spheres]
    ds = []
    for (l, _, r), c in zip(spheres, centres):
        ds += [shape(c) - r for shape in world]
    for i, (li, _, ri) in enumerate(spheres):
        for j in range(i + 1, len(spheres)):
            lj, _, rj = spheres[j]
            if li != lj and frozenset((li, lj)) not in ignore:
                ds.append(np.linalg.norm(centres[i] - centres[j]) - ri - rj)
    d = min(ds)
    return d, d >= 0


@pytest.mark.parametrize("robot,scene", [("panda", "ten_boxes"), ("panda", "cubby"),
                                         ("ur5", "ten_boxes"), ("ur5", "table_boxes")])
def test_collision_free_by_an_independent_computation(robot, scene):
    spheres_file = ROOT / f"data/robots/{robot}_spheres.yml"
    world_file = ROOT / f"data/worlds/{scene}.yml"
    spheres, ignore = read_spheres(spheres_file)
    world = read_world(world_file)
    r = antik.Robot.builtin(robot)
    # Our FK agrees with the published table's.
    q = np.array([0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.5][: r.n])
    assert np.abs(link_frames(robot, q)["tool"] - r.fk(q)).max() < 1e-12
    # Targets of random configurations that clear everything, by this computation.
    rng = np.random.default_rng(11)
    lim = r.limits
    qs = []
    while len(qs) < 300:
        q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random(r.n)
        if clearance(robot, spheres, ignore, world, q)[1]:
            qs.append(q)
    targets = r.fk(np.array(qs))
    res = antik.Solver(r, backend="cpu", spheres=spheres_file, world=world_file).solve(targets)
    good = 0
    for k in range(len(qs)):
        q = res.q[k, 0]
        d, free = clearance(robot, spheres, ignore, world, q)
        # The clearance column equals this computation.
        assert abs(res.clearance[k, 0] - d) < 1e-6, (k, res.clearance[k, 0], d)
        if not res.converged[k, 0]:
            continue
        assert free, (k, q, d)
        assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1])
        t = r.fk(q)
        assert np.abs(t[:3, 3] - targets[k][:3, 3]).max() < 1e-5
        good += 1
    assert good / len(qs) >= 0.995, f"{good} of {len(qs)} collision-free"


def test_a_world_as_a_dict_equals_its_file_and_bad_values_are_named():
    r = antik.Robot.builtin("ur5")
    spheres_file = ROOT / "data/robots/ur5_spheres.yml"
    world = {
        "cuboid": {"table": {"dims": np.array([0.7, 1.2, 0.05]), "pose": [0.65, 0.0, -0.025, 1, 0, 0, 0]},
                   "box": {"dims": [0.15, 0.15, 0.2], "pose": np.array([0.45, 0.35, 0.1, 1.0, 0, 0, 0])}},
        "halfspace": {"floor": {"normal": [0, 0, 1], "point": [0, 0, np.float64(-0.07)]}},
    }
    path = Path(__file__).parent / "_world_dict.yml"
    path.write_text(
        "cuboid:\n  table: {dims: [0.7, 1.2, 0.05], pose: [0.65, 0.0, -0.025, 1, 0, 0, 0]}\n"
        "  box: {dims: [0.15, 0.15, 0.2], pose: [0.45, 0.35, 0.1, 1, 0, 0, 0]}\n"
        "halfspace:\n  floor: {normal: [0, 0, 1], point: [0, 0, -0.07]}\n")
    try:
        rng = np.random.default_rng(3)
        lim = r.limits
        q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((40, r.n))
        targets = r.fk(q)
        a = antik.Solver(r, backend="cpu", spheres=spheres_file, world=world).solve(targets)
        b = antik.Solver(r, backend="cpu", spheres=spheres_file, world=path).solve(targets)
    finally:
        path.unlink()
    assert np.array_equal(a.q, b.q, equal_nan=True)
    assert np.array_equal(a.clearance, b.clearance, equal_nan=True)
    # The same obstacles as columns of arrays, one row each.
    columns = {
        "cuboid": {"dims": np.array([[0.7, 1.2, 0.05], [0.15, 0.15, 0.2]]),
                   "pose": np.array([[0.65, 0.0, -0.025, 1, 0, 0, 0], [0.45, 0.35, 0.1, 1, 0, 0, 0]])},
        "halfspace": {"normal": [[0, 0, 1]], "point": [[0, 0, -0.07]]},
    }
    c = antik.Solver(r, backend="cpu", spheres=spheres_file, world=columns).solve(targets)
    assert np.array_equal(a.q, c.q, equal_nan=True)
    with pytest.raises(ValueError, match="different lengths"):
        antik.Solver(r, backend="cpu", spheres=spheres_file,
                     world={"sphere": {"radius": [0.1, 0.2], "position": [[0, 0, 1]]}})
    bad = {"cuboid": {"box": {"dims": [0.1, -0.2, 0.1], "pose": [0, 0, 0, 1, 0, 0, 0]}}}
    with pytest.raises(ValueError, match=r"world \(a dict\).*box"):
        antik.Solver(r, backend="cpu", spheres=spheres_file, world=bad)
    with pytest.raises(TypeError, match="world"):
        antik.Solver(r, backend="cpu", spheres=spheres_file, world={"sphere": {"s": {"radius": object()}}})


def test_a_world_without_spheres_takes_them_from_the_urdf_primitives():
    r = antik.Robot.from_urdf(ROOT / "data/robots/puma560.urdf", "link0", "tool")
    world = {"halfspace": {"floor": {"normal": [0, 0, 1], "point": [0, 0, -0.07]}},
             "cuboid": {"crate": {"dims": [0.3, 0.3, 0.3], "pose": [0.6, 0.3, 0.15, 1, 0, 0, 0]}}}
    # The flange's mesh is fitted (found as package `puma` beside the URDF): no warning.
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = antik.Solver(r, backend="cpu", world=world)
    rng = np.random.default_rng(8)
    lim = r.limits
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((60, r.n))
    res = s.solve(r.fk(q))
    assert res.clearance.shape == (60, 1)
    ok = res.converged[:, 0]
    assert ok.sum() > 0
    # Every converged solution clears the crate by the primitives themselves: the
    # box on link2 and the ball on link3, placed by the FK of the chain cut there.
    link2 = antik.Robot.from_urdf(ROOT / "data/robots/puma560.urdf", "link0", "link2")
    link3 = antik.Robot.from_urdf(ROOT / "data/robots/puma560.urdf", "link0", "link3")
    lo, hi = np.array([0.45, 0.15, 0.0]), np.array([0.75, 0.45, 0.3])
    for k in np.flatnonzero(ok):
        assert res.clearance[k, 0] >= 0
        qk = res.q[k, 0]
        ball = (link3.fk(qk[:3]) @ np.array([0.0203, 0, 0.15, 1]))[:3]
        gap = np.linalg.norm(np.maximum(np.maximum(lo - ball, ball - hi), 0))
        assert gap >= 0.08 - 1e-9, (k, gap)
        f2 = link2.fk(qk[:2])
        for corner in np.array(np.meshgrid([-0.29, 0.29], [-0.07, 0.07], [-0.08, 0.08])).reshape(3, -1).T:
            p = (f2 @ np.append(corner + [0.2159, 0, 0.1], 1))[:3]
            assert not np.all((p > lo) & (p < hi)), (k, p)


def test_the_world_in_the_kernel_still_solves_collision_free():
    spheres_file = ROOT / "data/robots/ur5_spheres.yml"
    world_file = ROOT / "data/worlds/ten_boxes.yml"
    spheres, ignore = read_spheres(spheres_file)
    world = read_world(world_file)
    r = antik.Robot.builtin("ur5")
    rng = np.random.default_rng(21)
    lim = r.limits
    qs = []
    while len(qs) < 60:
        q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random(r.n)
        if clearance("ur5", spheres, ignore, world, q)[1]:
            qs.append(q)
    res = antik.Solver(r, backend="cpu", spheres=spheres_file, world=world_file,
                       kernel_collision=True).solve(r.fk(np.array(qs)))
    assert res.converged[:, 0].sum() >= 59
    for k in np.flatnonzero(res.converged[:, 0]):
        assert clearance("ur5", spheres, ignore, world, res.q[k, 0])[1]


def test_collision_options_without_a_collision_model_raise():
    robot = antik.Robot.builtin("panda")
    for kw in (dict(margin=0.02), dict(kernel_collision=True), dict(self_collision=False)):
        with pytest.raises(ValueError, match="collision model"):
            antik.Solver(robot, backend="cpu", **kw)
    # With one, a margin of a few robot units is fine (bounded by the reach).
    spheres = str(ROOT / "data/robots/panda_spheres.yml")
    antik.Solver(robot, backend="cpu", spheres=spheres, margin=0.5)
    with pytest.raises(ValueError, match="reach"):
        antik.Solver(robot, backend="cpu", spheres=spheres, margin=100.0)


def test_meshes_are_found_through_package_paths(tmp_path):
    import shutil
    (tmp_path / "pkg" / "meshes").mkdir(parents=True)
    shutil.copy(ROOT / "data/robots/puma/meshes/link6_collision.stl", tmp_path / "pkg/meshes/f.stl")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><link name="tip"><collision>'
        '<geometry><mesh filename="package://my_pkg/meshes/f.stl"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="t" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.3 0 0"/>'
        '</joint></robot>')
    r = antik.Robot.from_urdf(urdf, "a", "tip")
    # A box where the flange would be at q = 0: that pose is refused as colliding.
    world = {"cuboid": {"box": {"dims": [0.04, 0.04, 0.04], "pose": [0.3, 0, 0, 1, 0, 0, 0]}}}
    with pytest.raises(ValueError, match="my_pkg"):
        antik.Solver(r, backend="cpu", world=world)
    s = antik.Solver(r, backend="cpu", world=world, package_paths={"my_pkg": tmp_path / "pkg"})
    res = s.solve(r.fk(np.array([[0.0], [1.5]])), q0=np.array([[0.0], [1.5]]))
    assert res.status == ["collision", "ok"], res.status


def test_an_srdf_names_the_pairs_not_checked(tmp_path):
    r = antik.Robot.from_urdf(ROOT / "data/robots/puma560.urdf", "link0", "tool")
    world = {"cuboid": {"crate": {"dims": [0.2, 0.2, 0.2], "pose": [0.6, 0.3, 0.1, 1, 0, 0, 0]}}}
    # An SRDF that disables every link pair: the world alone is checked, exactly as
    # with self_collision=False; one that disables only link1-link3 leaves the
    # coarse envelope's permanent overlaps checked (the SRDF is the truth): every
    # target collides.
    links = ["link0", "link1", "link2", "link3", "link4", "link5", "link6", "tool"]
    every = "".join(f'<disable_collisions link1="{a}" link2="{b}"/>'
                    for i, a in enumerate(links) for b in links[i + 1:])
    srdf = tmp_path / "puma.srdf"
    srdf.write_text(f'<robot name="p">{every}</robot>')
    rng = np.random.default_rng(1)
    lim = r.limits
    T = r.fk(lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((20, r.n)))
    a = antik.Solver(r, backend="cpu", world=world, srdf=srdf).solve(T)
    b = antik.Solver(r, backend="cpu", world=world, self_collision=False).solve(T)
    assert a.status == b.status and np.array_equal(a.q, b.q, equal_nan=True)
    one = tmp_path / "one.srdf"
    one.write_text('<robot name="p"><disable_collisions link1="link1" link2="link3"/></robot>')
    c = antik.Solver(r, backend="cpu", world=world, srdf=one).solve(T)
    assert set(c.status) == {"collision"}, c.status
    bad = tmp_path / "bad.srdf"
    bad.write_text('<robot><disable_collisions link1="link1" link2="elbow"/></robot>')
    with pytest.raises(ValueError, match="elbow"):
        antik.Solver(r, backend="cpu", world=world, srdf=bad)
    with pytest.raises(ValueError, match="srdf"):
        antik.Solver(r, backend="cpu", srdf=srdf)


def test_a_finger_beside_the_chain_is_checked_where_it_is_held(tmp_path):
    # One revolute joint; a finger (a 2 cm box) on a prismatic joint beside the
    # tip, along y; a box 15 cm along y from the flange.
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><link name="tip"/>'
        '<link name="finger"><collision><geometry><box size="0.02 0.02 0.02"/></geometry>'
        '</collision></link>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="t" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.3 0 0"/>'
        '</joint>'
        '<joint name="grip" type="prismatic"><parent link="b"/><child link="finger"/>'
        '<origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="0" upper="0.2" effort="1" velocity="1"/></joint></robot>')
    r = antik.Robot.from_urdf(urdf, "a", "tip")
    world = {"cuboid": {"box": {"dims": [0.04, 0.04, 0.04], "pose": [0.3, 0.15, 0, 1, 0, 0, 0]}}}
    q = np.array([[0.0]])
    closed = antik.Solver(r, backend="cpu", world=world).solve(r.fk(q), q0=q)
    opened = antik.Solver(r, backend="cpu", world=world, hold={"grip": 0.15}).solve(r.fk(q), q0=q)
    assert closed.status == ["ok"] and opened.status == ["collision"], (closed.status, opened.status)
    with pytest.raises(ValueError, match="outside the joint's limits"):
        antik.Solver(r, backend="cpu", world=world, hold={"grip": 0.3})
    with pytest.raises(ValueError, match="joints held: grip"):
        antik.Solver(r, backend="cpu", world=world, hold={"thumb": 0.1})
    with pytest.raises(ValueError, match="hold"):
        antik.Solver(r, backend="cpu", hold={"grip": 0.1})


@pytest.mark.parametrize("robot,scene", [("panda", "cubby"), ("ur5", "table_boxes")])
def test_solver_clearance_is_the_independent_computation(robot, scene):
    # Solver.clearance of random configurations, colliding ones included, against
    # the distances computed here; one vector gives single values.
    spheres_file = ROOT / f"data/robots/{robot}_spheres.yml"
    world_file = ROOT / f"data/worlds/{scene}.yml"
    spheres, ignore = read_spheres(spheres_file)
    world = read_world(world_file)
    r = antik.Robot.builtin(robot)
    s = antik.Solver(r, backend="cpu", spheres=spheres_file, world=world_file)
    rng = np.random.default_rng(5)
    lim = r.limits
    qs = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((200, r.n))
    got = s.clearance(qs)
    assert got["distance"].shape == (200,) and got["free"].dtype == bool
    free = 0
    for k, q in enumerate(qs):
        d, ok = clearance(robot, spheres, ignore, world, q)
        assert abs(got["distance"][k] - d) < 1e-9, (k, got["distance"][k], d)
        assert got["free"][k] == ok, k
        free += ok
    assert 0 < free < 200, "both free and colliding configurations are checked"
    one = s.clearance(qs[0])
    assert one["distance"] == got["distance"][0] and one["link"] == got["link"][0]
    assert isinstance(one["free"], bool)
    with pytest.raises(ValueError, match="no collision model"):
        antik.Solver(r, backend="cpu").clearance(qs[0])
    bad = qs[:3].copy()
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="row 1"):
        s.clearance(bad)
    with pytest.raises(ValueError, match="expected shape"):
        s.clearance(qs[:, :2])


def test_spheres_is_antik_spheres_to_the_byte(tmp_path):
    # antik.spheres and the command line share the library's rule: the same file for
    # the same options, from the links and from a URDF's geometry.
    sys.path.insert(0, str(Path(__file__).parent))
    from test_antik import antik_binary
    exe = antik_binary()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("no antik binary: run cargo build first")
        pytest.skip("no antik binary")
    urdf = "data/robots/puma560.urdf"
    cases = [
        (antik.Robot.builtin("stanford"), dict(source="links", radius=0.05, samples=300),
         ["--robot", "stanford", "--from", "links", "--radius", "0.05", "--samples", "300"]),
        (antik.Robot.from_urdf(urdf), dict(samples=200),
         ["--robot", urdf, "--samples", "200"]),
        (antik.Robot.from_urdf(urdf), dict(source="links", samples=100),
         ["--robot", urdf, "--from", "links", "--samples", "100"]),
    ]
    for robot, kw, args in cases:
        cli = subprocess.run([str(exe), "spheres", *args, "--out", "-"], cwd=ROOT, check=True,
                             capture_output=True, text=True).stdout
        py = antik.spheres(robot, **kw)
        assert py == cli, args
        # The text is a sphere model the solver reads.
        model = tmp_path / "s.yml"
        model.write_text(py)
        s = antik.Solver(robot, backend="cpu", spheres=model)
        assert s.clearance(np.zeros(robot.n))["link"] != ""
    stanford = antik.Robot.builtin("stanford")
    for kw, says in [(dict(radius=-1), "radius"), (dict(max_error=0.0), "max_error"),
                     (dict(samples=0), "samples"), (dict(source="mesh"), "source"),
                     (dict(source="links", srdf="x.srdf"), "srdf")]:
        with pytest.raises(ValueError, match=says):
            antik.spheres(stanford, **kw)
    with pytest.raises(TypeError, match="Robot.builtin"):
        antik.Robot("ur5")
