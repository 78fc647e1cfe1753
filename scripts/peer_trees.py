"""Peers on antik's several-target files (made by `antik sample --target`): a plain
damped least squares on Pinocchio (CLIK written plainly: the stacked frame Jacobians,
up to 20 starts of 200 iterations, joints clamped into the limits) and, when it is
installed, pink (pin-pink, differential IK through a QP with daqp). Each row is
judged by Pinocchio's frames at 1e-5 m and 1e-4 rad with every joint inside its
limits. One thread. Prints one JSON line per peer and case.

Usage: python scripts/peer_trees.py ROBOTS_DIR CASE=FILE.csv ... [--rows N]
CASE is one of baxter, pr2, g1, g1-floating, allegro (the URDF and targets follow).
"""
import json
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

URDF = {
    "baxter": "baxter_description/urdf/baxter.urdf",
    "pr2": "pr2_description/urdf/pr2.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "g1-floating": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "allegro": "allegro_hand_description/urdf/allegro_right_hand.urdf",
}
POS, ROT = 1e-5, 1e-4


def read_targets(path):
    """{label: (N, 7) or (N, 3)} from a target CSV, in header order."""
    import csv
    with open(path) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], np.array([[float(v) for v in r[1:]] for r in rows[1:]])
    out, col = {}, 1
    while col < len(head):
        label = head[col].rsplit(".", 1)[0]
        n = 7 if col + 3 < len(head) and head[col + 3] == f"{label}.qw" else 3
        out[label] = data[:, col - 1:col - 1 + n]
        col += n
    return out


def se3(v):
    if len(v) == 3:
        return pin.SE3(np.eye(3), np.array(v))
    return pin.SE3(pin.Quaternion(v[3], v[4], v[5], v[6]).toRotationMatrix(), np.array(v[:3]))


class Problem:
    def __init__(self, robots, case):
        path = os.path.join(robots, URDF[case])
        self.floating = case.endswith("floating")
        self.model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if self.floating \
            else pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        m = self.model
        self.lo = np.where(np.isfinite(m.lowerPositionLimit), m.lowerPositionLimit, -np.pi)
        self.hi = np.where(np.isfinite(m.upperPositionLimit), m.upperPositionLimit, np.pi)
        if self.floating:
            self.lo[:7], self.hi[:7] = -1e10, 1e10
        # Joints with 2 entries (continuous) stay unclamped.
        self.clamp = np.zeros(m.nq, bool)
        for j in m.joints[1:]:
            if j.nq == 1:
                self.clamp[j.idx_q] = True

    def random(self, rng):
        q = pin.randomConfiguration(self.model, self.lo, self.hi) if not self.floating else None
        if q is None:
            q = pin.neutral(self.model)
            q[7:] = rng.uniform(self.lo[7:], self.hi[7:])
        return q

    def met(self, q, frames, goals, kinds):
        pin.framesForwardKinematics(self.model, self.data, q)
        inside = np.all((q[self.clamp] >= self.lo[self.clamp] - 1e-12) & (q[self.clamp] <= self.hi[self.clamp] + 1e-12))
        for f, g, k in zip(frames, goals, kinds):
            m = self.data.oMf[f]
            if np.abs(m.translation - g.translation).max() > POS if k == 3 else np.linalg.norm(m.translation - g.translation) > POS:
                return False
            if k == 7 and np.linalg.norm(pin.log3(m.rotation.T @ g.rotation)) > ROT:
                return False
        return bool(inside)


def dls(p, frames, goals, kinds, rng, starts=20, iters=200, lam=1e-6):
    m, d = p.model, p.data
    for s in range(starts):
        q = pin.neutral(m) if s == 0 else p.random(rng)
        if s == 0:
            q[p.clamp] = np.clip(0.0, p.lo[p.clamp], p.hi[p.clamp])
        for _ in range(iters):
            pin.computeJointJacobians(m, d, q)
            pin.updateFramePlacements(m, d)
            es, js = [], []
            for f, g, k in zip(frames, goals, kinds):
                cur = d.oMf[f]
                ep = g.translation - cur.translation
                J = pin.getFrameJacobian(m, d, f, pin.LOCAL_WORLD_ALIGNED)
                if k == 7:
                    er = pin.log3(g.rotation @ cur.rotation.T)
                    es.append(np.concatenate([ep, er]))
                    js.append(J)
                else:
                    es.append(ep)
                    js.append(J[:3])
            e, J = np.concatenate(es), np.vstack(js)
            if p.met(q, frames, goals, kinds):
                return True
            dq = J.T @ np.linalg.solve(J @ J.T + lam * np.eye(len(e)), e)
            q = pin.integrate(m, q, dq)
            q[p.clamp] = np.clip(q[p.clamp], p.lo[p.clamp], p.hi[p.clamp])
        if p.met(q, frames, goals, kinds):
            return True
    return False


def pink_solve(p, frames, labels, goals, kinds, rng, starts=20, iters=200):
    import pink
    from pink.tasks import FrameTask
    for s in range(starts):
        q = pin.neutral(p.model) if s == 0 else p.random(rng)
        q[p.clamp] = np.clip(q[p.clamp], p.lo[p.clamp], p.hi[p.clamp])
        conf = pink.Configuration(p.model, p.data, q)
        tasks = []
        for lab, g, k in zip(labels, goals, kinds):
            t = FrameTask(lab, position_cost=1.0, orientation_cost=1.0 if k == 7 else 0.0)
            t.set_target(g)
            tasks.append(t)
        for _ in range(iters):
            if p.met(conf.q, frames, goals, kinds):
                return True
            try:
                v = pink.solve_ik(conf, tasks, dt=1.0, solver="daqp")
            except Exception:  # noqa: BLE001 (an infeasible QP ends the start)
                break
            conf.integrate_inplace(v, 1.0)
        if p.met(conf.q, frames, goals, kinds):
            return True
    return False


def main():
    args = sys.argv[1:]
    rows = 100
    if "--rows" in args:
        i = args.index("--rows")
        rows = int(args[i + 1])
        del args[i:i + 2]
    robots, cases = args[0], [a.split("=", 1) for a in args[1:]]
    for case, file in cases:
        p = Problem(robots, case)
        targets = read_targets(file)
        labels = list(targets)
        frames = [p.model.getFrameId(lab) for lab in labels]
        kinds = [targets[lab].shape[1] for lab in labels]
        peers = [("pinocchio-dls", dls)]
        try:
            import pink  # noqa: F401
            peers.append(("pink", lambda p, f, g, k, r: pink_solve(p, f, labels, g, k, r)))
        except ImportError:
            pass
        for name, fn in peers:
            rng = np.random.default_rng(0)
            n = rows if name != "pink" else min(rows, 50)
            ok, t0 = 0, time.perf_counter()
            for r in range(n):
                goals = [se3(targets[lab][r]) for lab in labels]
                ok += fn(p, frames, goals, kinds, rng)
            dt = time.perf_counter() - t0
            print(json.dumps({"peer": name, "case": case, "rows": n, "success": ok / n,
                              "solves_per_s": n / dt}), flush=True)


if __name__ == "__main__":
    main()
