"""``antik.view``: the page of a solve's result (its converged rows, each with its
target), of a map and of a placement, the same scene as ``antik view`` builds from
the same inputs, shown inline in Jupyter through a sandboxed iframe, and bad input
refused with ValueError naming it."""
import base64
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import antik

ROOT = pathlib.Path(__file__).resolve().parents[2]


def scene(html):
    start = html.index('id="antik-data">') + len('id="antik-data">')
    end = html.index("</script>", start)
    return json.loads(html[start:end].replace("<\\/", "</"))


def floats(b64):
    return np.frombuffer(base64.b64decode(b64), dtype="<f4")


def test_a_result_shows_its_converged_rows_each_with_its_target():
    robot = antik.Robot.builtin("ur5")
    rng = np.random.default_rng(3)
    poses = robot.fk(rng.uniform(-2, 2, (30, 6)))
    poses[4, 0, 3] += 10.0  # out of reach: no converged row
    res = antik.Solver(robot).solve(poses)
    v = antik.view(robot, res, targets=poses)
    d = scene(v.html)
    ok = res.converged[:, 0]
    assert not ok[4] and ok.sum() >= 25
    assert d["frames"]["count"] == ok.sum()
    assert d["frames"]["target"] == [int(i) for i in np.nonzero(ok)[0]]
    assert d["targets"]["count"] == 30
    # The frames' joints are the result's, to f32.
    q = floats(d["frames"]["q"]).reshape(-1, 6)
    np.testing.assert_allclose(q, res.q[ok, 0], atol=1e-6)
    r = v._repr_html_()
    assert r.startswith("<iframe srcdoc=") and 'sandbox="allow-scripts"' in r
    assert "<script" not in r  # escaped inside the attribute


def antik_binary():
    for p in (ROOT / "target/release/antik", ROOT / "target/debug/antik"):
        if p.exists():
            return p
    if os.environ.get("CI"):
        pytest.fail("no antik binary: run cargo build first")
    pytest.skip("no antik binary (cargo build)")


def test_the_same_scene_as_the_command_line(tmp_path):
    exe = antik_binary()
    robot = antik.Robot.builtin("puma560")
    q = np.array([[0.1, -0.5, 0.3, 0.0, 0.4, 0.0], [1.0, 0.2, -0.3, 0.5, -0.2, 0.1]])
    f = tmp_path / "q.csv"
    f.write_text("id,q1,q2,q3,q4,q5,q6\n" + "".join(
        f"r{k}," + ",".join(repr(float(x)) for x in row) + "\n" for k, row in enumerate(q)))
    out = tmp_path / "cli.html"
    subprocess.run([str(exe), "view", "--robot",
                    "puma560", "--solutions", str(f), "--title", "t", "--out", str(out)],
                   cwd=ROOT, check=True, capture_output=True)
    cli = scene(out.read_text())
    py = scene(antik.view(robot, q, labels=["r0", "r1"], title="t").html)
    assert py == cli


def test_a_map_and_a_placement(tmp_path):
    robot = antik.Robot.builtin("ur5")
    m = antik.reach(robot, resolution=0.25, orientations=6)
    d = scene(antik.view(robot, reach=m).html)
    assert d["kind"] == "reach" and d["reach"]["count"] == int((m["index"] > 0).sum())
    base = np.eye(4)
    base[:3, 3] = [0.5, 0.2, 0.0]
    rng = np.random.default_rng(5)
    lim = robot.limits
    tasks = base @ robot.fk(lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((12, 6)))
    p = antik.place(robot, tasks, region=(0.0, 1.0, -0.3, 0.7), yaw_steps=4, map=m, confirm=3, climb=0)
    v = antik.view(robot, place=p, targets=tasks)
    d = scene(v.html)
    assert d["kind"] == "place"
    assert d["frames"]["count"] == int(p["reached"].sum())
    np.testing.assert_allclose(d["place"]["best"][:3], p["candidates"][0][:3])
    path = tmp_path / "v.html"
    v.save(path)
    assert path.read_text() == v.html and not (tmp_path / "v.html.partial").exists()


def test_bad_input_is_refused_naming_it():
    robot = antik.Robot.builtin("ur5")
    with pytest.raises(ValueError, match=r"q: expected shape \(N, 6\)"):
        antik.view(robot, np.zeros((3, 7)))
    with pytest.raises(ValueError, match="labels"):
        antik.view(robot, np.zeros((3, 6)), labels=["a"])
    with pytest.raises(ValueError, match="not antik.place's"):
        antik.view(robot, place={"x": [0.0]})
    other = antik.reach(antik.Robot.builtin("puma560"), resolution=0.4, orientations=4)
    with pytest.raises(ValueError, match="puma560"):
        antik.view(robot, reach=other)
    with pytest.raises(FileNotFoundError):
        antik.view(robot, place=os.path.join("no", "such.npz"))


def test_save_never_writes_over_an_input_nor_onto_a_folder(tmp_path):
    import shutil
    urdf = tmp_path / "puma560.urdf"
    shutil.copytree(ROOT / "data" / "robots" / "puma", tmp_path / "puma")
    shutil.copy(ROOT / "data" / "robots" / "puma560.urdf", urdf)
    # A visual mesh for link 1 (the flange's collision mesh will do).
    shutil.copy(tmp_path / "puma" / "meshes" / "link6_collision.stl",
                tmp_path / "puma" / "meshes" / "link1.stl")
    robot = antik.Robot.from_urdf(str(urdf), "link0", "tool")
    page = antik.view(robot, np.zeros((1, 6)))
    before = urdf.read_bytes()
    mesh = tmp_path / "puma" / "meshes" / "link1.stl"
    mesh_before = mesh.read_bytes()
    for target in (urdf, mesh):
        with pytest.raises(ValueError, match="input"):
            page.save(target)
    assert urdf.read_bytes() == before and mesh.read_bytes() == mesh_before
    folder = tmp_path / "pages"
    folder.mkdir()
    with pytest.raises(ValueError):
        page.save(folder)
    assert list(folder.iterdir()) == [] and not (tmp_path / "pages.partial").exists()
    out = tmp_path / "page.html"
    page.save(out)
    assert out.read_text(encoding="utf-8") == page.html
    assert not (tmp_path / "page.html.partial").exists()


def test_rows_that_are_not_numbers_are_refused_naming_the_row():
    robot = antik.Robot.builtin("ur5")
    for bad in (np.nan, np.inf, None):
        q = np.zeros((3, 6), dtype=object)
        q[1, 2] = bad
        with pytest.raises(ValueError, match="q: row 1"):
            antik.view(robot, q)
