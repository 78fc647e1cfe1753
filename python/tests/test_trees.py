"""Several targets on URDF trees, judged by an independent FK (Pinocchio's frames):
every converged row meets every target within its tolerance with every joint inside
the URDF's limits, and at least 99.5 % of rows made by FK of random configurations
converge, on Baxter's two grippers, PR2's two tool frames with the shared torso, the
Unitree G1's hands and feet (pelvis fixed, and floating), the Allegro hand's four
fingertips (position only) and Baxter's right gripper in the left one's frame."""
import os
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import antik

pin = pytest.importorskip("pinocchio")


def robot_data():
    p = os.environ.get("ANTIK_ROBOT_DATA")
    if p and pathlib.Path(p, "panda_description").is_dir():
        return pathlib.Path(p)
    if os.environ.get("REQUIRE_ROBOT_DATA") == "1":
        raise AssertionError(f"REQUIRE_ROBOT_DATA=1 but ANTIK_ROBOT_DATA ({p!r}) is not example-robot-data's robots folder")
    pytest.skip("no ANTIK_ROBOT_DATA")


G1 = ["left_rubber_hand", "right_rubber_hand", "left_ankle_roll_link", "right_ankle_roll_link"]
CASES = [
    ("baxter", "baxter_description/urdf/baxter.urdf", {"left_gripper": "pose", "right_gripper": "pose"}, False),
    ("pr2", "pr2_description/urdf/pr2.urdf",
     {"l_gripper_tool_frame": "pose", "r_gripper_tool_frame": "pose"}, False),
    ("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", {k: "pose" for k in G1}, False),
    ("g1 floating", "g1_description/urdf/g1_29dof_rev_1_0.urdf", {k: "pose" for k in G1}, True),
    ("allegro", "allegro_hand_description/urdf/allegro_right_hand.urdf",
     {f"link_{k}.0_tip": "position" for k in (3, 7, 11, 15)}, False),
    ("baxter relative", "baxter_description/urdf/baxter.urdf", {"right_gripper@left_gripper": "pose"}, False),
]
ROWS = 400
POS_TOL, ROT_TOL = 1e-5, 1e-4
# Pinocchio's FK and antik's differ in the last bits: a converged row must meet the
# tolerance to this much more.
SLACK = 1e-9


def mimics(path):
    """{joint: (master, multiplier, offset)} from the URDF's <mimic> elements."""
    out = {}
    for j in ET.parse(path).getroot().iter("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)), float(m.get("offset", 0)))
    return out


def pin_config(model, names, q, mimic, base):
    """Pinocchio's configuration of antik's free joints ``q`` (by name), the mimic
    joints from their masters, the root at ``base`` (x y z qw qx qy qz) when the model
    has a free flyer."""
    value = dict(zip(names, q))
    for j, (master, mul, off) in mimic.items():
        value[j] = mul * value[master] + off
    c = pin.neutral(model)
    for jid in range(1, model.njoints):
        name, jm = model.names[jid], model.joints[jid]
        iq = jm.idx_q
        if jm.shortname() == "JointModelFreeFlyer":
            c[iq:iq + 3] = base[:3]
            c[iq + 3:iq + 7] = [base[4], base[5], base[6], base[3]]  # x y z w
        elif jm.nq == 2:  # continuous: cos, sin
            c[iq:iq + 2] = [np.cos(value.get(name, 0.0)), np.sin(value.get(name, 0.0))]
        else:
            c[iq] = value.get(name, 0.0)
    return c


def rot_angle(a, b):
    r = a.T @ b
    return float(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1)))


@pytest.mark.parametrize("name,file,targets,floating", CASES, ids=[c[0] for c in CASES])
def test_several_targets_judged_by_pinocchio(name, file, targets, floating):
    path = robot_data() / file
    tree = antik.Tree.from_urdf(path)
    solver = antik.TargetSolver(tree, floating_base=floating)
    poses, q_true, _ = solver.sample(targets, ROWS, seed=5)
    res = solver.solve_targets(poses)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if floating \
        else pin.buildModelFromUrdf(str(path))
    data = model.createData()
    mimic = mimics(path)
    names = tree.joint_names
    # The URDF's limits, read by Pinocchio, on every free joint that has one.
    lo, hi = {}, {}
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        if jm.nq == 1:
            lo[model.names[jid]] = model.lowerPositionLimit[jm.idx_q]
            hi[model.names[jid]] = model.upperPositionLimit[jm.idx_q]
    met = 0
    for k in range(ROWS):
        base = res.base[k] if floating else np.array([0, 0, 0, 1, 0, 0, 0.0])
        pin.framesForwardKinematics(model, data, pin_config(model, names, res.q[k], mimic, base))
        ok = True
        for label, kind in targets.items():
            link, _, ref = label.partition("@")
            m = data.oMf[model.getFrameId(link)]
            if ref:
                m = data.oMf[model.getFrameId(ref)].inverse() * m
            want = poses[label][k]
            pe = float(np.linalg.norm(m.translation - want[:3])) if kind == "pose" \
                else float(np.abs(m.translation - want[:3]).max())
            ok &= pe <= POS_TOL + SLACK
            if kind == "pose":
                r = pin.Quaternion(want[3], want[4], want[5], want[6]).toRotationMatrix()
                ok &= rot_angle(m.rotation, r) <= ROT_TOL + SLACK
        inside = all(lo[j] - 1e-12 <= v <= hi[j] + 1e-12 for j, v in zip(names, res.q[k]) if j in lo)
        if res.converged[k]:
            assert ok and inside, f"{name} row {k}: converged, but Pinocchio's FK or limits disagree"
        met += bool(ok and inside)
    assert met >= 0.995 * ROWS, f"{name}: {met}/{ROWS} rows meet every target"


def test_tree_fk_matches_pinocchio_and_the_sample():
    path = robot_data() / "g1_description/urdf/g1_29dof_rev_1_0.urdf"
    tree = antik.Tree.from_urdf(path)
    solver = antik.TargetSolver(tree, floating_base=True)
    poses, q, base = solver.sample({"left_rubber_hand": "pose"}, 20, seed=2)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = model.createData()
    fid = model.getFrameId("left_rubber_hand")
    for k in range(20):
        pin.framesForwardKinematics(model, data, pin_config(model, tree.joint_names, q[k], {}, base[k]))
        m = tree.fk(q[k], ["left_rubber_hand"], base=base[k])[0]
        assert np.allclose(m[:3, :3], data.oMf[fid].rotation, atol=1e-12)
        assert np.allclose(m[:3, 3], data.oMf[fid].translation, atol=1e-12)
        assert np.allclose(m[:3, 3], poses["left_rubber_hand"][k][:3], atol=1e-12)


def test_bad_targets_are_refused_by_name():
    path = robot_data() / "baxter_description/urdf/baxter.urdf"
    tree = antik.Robot.from_urdf_tree(path)
    assert tree.root == "base" and "left_gripper" in tree.links
    solver = antik.TargetSolver(tree)
    one = np.array([[0.5, 0.2, 0.3, 1, 0, 0, 0.0]])
    with pytest.raises(ValueError, match="no_such_link"):
        solver.solve_targets({"no_such_link": one})
    with pytest.raises(ValueError, match="two different links"):
        solver.solve_targets({"left_gripper@left_gripper": one})
    with pytest.raises(ValueError, match="no joint moves link `base`"):
        solver.solve_targets({"base": one})
    with pytest.raises(ValueError, match="expected shape"):
        solver.solve_targets({"left_gripper": np.zeros((1, 5))})
    with pytest.raises(ValueError, match="rows, the first target has"):
        solver.solve_targets({"left_gripper": one, "right_gripper": np.vstack([one, one])})
    with pytest.raises(ValueError, match="norm"):
        solver.solve_targets({"left_gripper": np.array([[0.5, 0.2, 0.3, 2, 0, 0, 0.0]])})
    # Far out of reach: a row with its best attempt, not an error.
    far = np.array([[5.0, 0, 0, 1, 0, 0, 0]])
    res = solver.solve_targets({"left_gripper": far})
    assert res.status == ["no_solution"] and res.pos_err[0] > 1


def test_posture_goal_keeps_the_targets():
    path = robot_data() / "g1_description/urdf/g1_29dof_rev_1_0.urdf"
    tree = antik.Tree.from_urdf(path)
    targets = {k: "pose" for k in G1}
    plain = antik.TargetSolver(tree)
    posed = antik.TargetSolver(tree, posture="middle")
    poses, _, _ = plain.sample(targets, 40, seed=8)
    a, b = plain.solve_targets(poses), posed.solve_targets(poses)
    mid = tree.limits.mean(axis=1)
    ca = ((a.q - mid) ** 2).sum(axis=1)
    cb = ((b.q - mid) ** 2).sum(axis=1)
    assert (a.converged == b.converged).all()
    ok = a.converged
    assert (cb[ok] <= ca[ok] + 1e-9).all() and cb[ok].sum() < 0.95 * ca[ok].sum()
    with pytest.raises(ValueError, match="posture"):
        antik.TargetSolver(tree, posture=np.zeros(3))


def test_look_at_judged_by_pinocchio():
    """PR2's head looks at points while its left gripper holds a pose: the head's x
    axis through each point within 1e-4 rad, by Pinocchio's frames (the torso lift
    moves both)."""
    path = robot_data() / "pr2_description/urdf/pr2.urdf"
    tree = antik.Tree.from_urdf(path)
    solver = antik.TargetSolver(tree, look_at={"head_tilt_link": [1, 0, 0]})
    targets = {"head_tilt_link": "position", "l_gripper_tool_frame": "pose"}
    poses, _, _ = solver.sample(targets, 200, seed=3)
    res = solver.solve_targets(poses)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    mimic = mimics(path)
    head = model.getFrameId("head_tilt_link")
    met = 0
    for k in range(200):
        pin.framesForwardKinematics(model, data, pin_config(model, tree.joint_names, res.q[k], mimic, None))
        m = data.oMf[head]
        d = poses["head_tilt_link"][k] - m.translation
        a = m.rotation[:, 0]
        angle = np.arctan2(np.linalg.norm(np.cross(a, d)), a @ d)
        ok = angle <= 1e-4 + SLACK
        if res.converged[k]:
            assert ok, f"row {k}: converged but the head is {angle} rad off"
        met += bool(ok and res.converged[k])
    assert met >= 0.99 * 200, met
    with pytest.raises(ValueError, match="look_at"):
        antik.TargetSolver(tree, look_at={"head_tilt_link": [0, 0, 0]})


def test_a_trajectory_follows_a_smooth_path():
    path = robot_data() / "baxter_description/urdf/baxter.urdf"
    tree = antik.Tree.from_urdf(path)
    solver = antik.TargetSolver(tree)
    lim = tree.limits
    mid, amp = lim.mean(axis=1), (lim[:, 1] - lim[:, 0]) * 0.2
    t = np.linspace(0, 1, 60)[:, None]
    q = mid + amp * np.sin(t + np.arange(tree.n))
    m = tree.fk(q, ["left_gripper", "right_gripper"])
    res = solver.solve_trajectory({"left_gripper": m[:, 0], "right_gripper": m[:, 1]}, q0=q[0])
    assert res.converged.all()
    assert res.max_step.shape == (60,) and np.nanmax(res.max_step) < 0.1
    assert res.status == ["ok"] * 60
