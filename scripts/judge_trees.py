"""Judges `antik solve`'s several-target solutions by an independent FK (Pinocchio's
frames): a row passes when every target of the target file is met within 1e-5 m and
1e-4 rad (position targets: each axis within 1e-5) with every joint inside the
URDF's limits. Prints one JSON line a file.

Usage: python scripts/judge_trees.py URDF TARGETS.csv SOLUTIONS.csv [--floating-base]
"""
import csv
import json
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin


def main():
    args = [a for a in sys.argv[1:] if a != "--floating-base"]
    floating = "--floating-base" in sys.argv
    urdf, targets_file, solutions_file = args
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()) if floating \
        else pin.buildModelFromUrdf(urdf)
    data = model.createData()
    mimic = {}
    for j in ET.parse(urdf).getroot().iter("joint"):
        m = j.find("mimic")
        if m is not None:
            mimic[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)), float(m.get("offset", 0)))
    with open(targets_file) as f:
        trows = list(csv.reader(f))
    with open(solutions_file) as f:
        srows = list(csv.reader(f))
    th, sh = trows[0], srows[0]
    labels = []
    for c in th[1:]:
        lab, field = c.rsplit(".", 1)
        if field == "x":
            labels.append((lab, f"{lab}.qw" in th))
    passed = 0
    for t, s in zip(trows[1:], srows[1:]):
        skip = ("id", "converged", "pos_err", "rot_err", "iterations", "status")
        value = {h: float(v) for h, v in zip(sh, s) if h not in skip and not h.startswith("base.")
                 and not h.endswith((".pos_err", ".rot_err"))}
        for j, (master, mul, off) in mimic.items():
            value[j] = mul * value.get(master, 0.0) + off
        q = pin.neutral(model)
        ok = True
        for jid in range(1, model.njoints):
            jm, name = model.joints[jid], model.names[jid]
            i = jm.idx_q
            if jm.shortname() == "JointModelFreeFlyer":
                b = [float(s[sh.index(f"base.{k}")]) for k in ("x", "y", "z", "qw", "qx", "qy", "qz")]
                q[i:i + 7] = [b[0], b[1], b[2], b[4], b[5], b[6], b[3]]
            elif jm.nq == 2:
                v = value.get(name, 0.0)
                q[i:i + 2] = [np.cos(v), np.sin(v)]
            else:
                v = value.get(name, 0.0)
                q[i] = v
                ok &= model.lowerPositionLimit[i] - 1e-12 <= v <= model.upperPositionLimit[i] + 1e-12
        pin.framesForwardKinematics(model, data, q)
        tv = {h: float(v) for h, v in zip(th[1:], t[1:])}
        for lab, pose in labels:
            link, _, ref = lab.partition("@")
            m = data.oMf[model.getFrameId(link)]
            if ref:
                m = data.oMf[model.getFrameId(ref)].inverse() * m
            p = np.array([tv[f"{lab}.{k}"] for k in "xyz"])
            if pose:
                ok &= np.linalg.norm(m.translation - p) <= 1e-5
                r = pin.Quaternion(*[tv[f"{lab}.{k}"] for k in ("qw", "qx", "qy", "qz")]).toRotationMatrix()
                ok &= np.linalg.norm(pin.log3(m.rotation.T @ r)) <= 1e-4
            else:
                ok &= np.abs(m.translation - p).max() <= 1e-5
        passed += bool(ok)
    n = len(trows) - 1
    print(json.dumps({"solutions": solutions_file, "rows": n, "passed": passed, "success": passed / n}))


if __name__ == "__main__":
    main()
