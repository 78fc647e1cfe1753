#!/usr/bin/env python3
"""Writes data/poses/shelf_grasps.csv: 50 grasp poses inside the two compartments of
data/worlds/shelf.yml (world frame), the tool's z axis (the approach) horizontal
into the shelf within ±20° of +x, turned about the approach by up to ±45°, 10 cm
above a board, 10 to 25 cm deep. Deterministic (seed 7); standard library only."""
import math
import random
import sys

def quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1*w2 - x1*x2 - y1*y2 - z1*z2, w1*x2 + x1*w2 + y1*z2 - z1*y2,
            w1*y2 - x1*z2 + y1*w2 + z1*x2, w1*z2 + x1*y2 - y1*x2 + z1*w2)

def axis_angle(ax, a):
    s = math.sin(a / 2)
    return (math.cos(a / 2), ax[0]*s, ax[1]*s, ax[2]*s)

def main(out):
    rng = random.Random(7)
    rows = ["id,x,y,z,qw,qx,qy,qz"]
    for k in range(50):
        board = 0.40 if k % 2 == 0 else 0.75
        x = 0.90 + rng.uniform(0.10, 0.25)
        y = rng.uniform(-0.35, 0.35)
        z = board + 0.10
        # Tool z along +x (a turn of 90° about y), turned about it, then yawed.
        q = axis_angle((0, 1, 0), math.pi / 2)
        q = quat_mul(q, axis_angle((0, 0, 1), rng.uniform(-math.pi / 4, math.pi / 4)))
        q = quat_mul(axis_angle((0, 0, 1), rng.uniform(-math.radians(20), math.radians(20))), q)
        rows.append(f"g{k},{x:.4f},{y:.4f},{z:.4f}," + ",".join(f"{v:.9f}" for v in q))
    with open(out, "w") as f:
        f.write("\n".join(rows) + "\n")

if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "data/poses/shelf_grasps.csv")
