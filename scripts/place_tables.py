#!/usr/bin/env python3
"""The base-placement tables of docs/BENCHMARKS.md (`antik place`, 2 threads):
1. speed: the vote over 10 000 (x, y, yaw) candidates for the 50 shelf grasps from
   the 5 cm Panda map (median of 5 runs), reading the map, and inverting it
   (`antik invert`, median of 3), beside the time to build the map;
2. quality against brute force (IK of every task at every base of the grid:
   `--confirm` every candidate) for two task sets of a free Panda and of a Panda
   with joint 1 held (a base's yaw then matters): where the placement's best base
   (the best confirmed of the vote's top 10) stands in brute force's ranking, and
   the vote's estimate against the share confirmed at the vote's top 10, graded by
   Franka's DH table written out here (not antik's FK);
3. the shelf: 50 grasps, the Panda 35 cm up on a mobile base among the shelf and
   the floor (data/worlds/shelf.yml), collision-aware; brute force over the same
   grid.
Prints Markdown. Usage: scripts/place_tables.py   (ANTIK=target/release/antik)"""
import os
import re
import statistics
import subprocess
import tempfile
import time

import numpy as np

ANTIK = os.environ.get("ANTIK", "target/release/antik")
tmp = tempfile.mkdtemp()
SHELF = ["--spheres", "data/robots/panda_spheres.yml", "--world", "data/worlds/shelf.yml"]
GRASPS = "data/poses/shelf_grasps.csv"
LIMITS = np.array([[-2.8973, 2.8973], [-1.7628, 1.7628], [-2.8973, 2.8973], [-3.0718, -0.0698],
                   [-2.8973, 2.8973], [-0.0175, 3.7525], [-2.8973, 2.8973]])


def run(*args):
    t0 = time.time()
    p = subprocess.run([ANTIK, *args], capture_output=True, text=True, check=True)
    return p, time.time() - t0


def fk(q):
    """Franka's modified DH table, flange 0.107 m: (4, 4)."""
    rows = [(0, 0.333, 0), (0, 0, -np.pi / 2), (0, 0.316, np.pi / 2), (0.0825, 0, np.pi / 2),
            (-0.0825, 0.384, -np.pi / 2), (0, 0, np.pi / 2), (0.088, 0, np.pi / 2)]
    t = np.eye(4)
    for (a, d, al), th in zip(rows, q):
        ca, sa, ct, st = np.cos(al), np.sin(al), np.cos(th), np.sin(th)
        t = t @ np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d],
                          [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])
    return t @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.107], [0, 0, 0, 1.0]])


def quat_matrix(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def pose(row):
    t = np.eye(4)
    t[:3, :3] = quat_matrix(*row[3:7])
    t[:3, 3] = row[:3]
    return t


def base(x, y, yaw, z, mount_z=0.0):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, z + mount_z], [0, 0, 0, 1.0]])


def judged(q, b, task):
    if not np.isfinite(q).all() or (q < LIMITS[:, 0] - 1e-9).any() or (q > LIMITS[:, 1] + 1e-9).any():
        return False
    got = b @ fk(q)
    dr = got[:3, :3].T @ task[:3, :3]
    angle = np.arccos(np.clip((np.trace(dr) - 1) / 2, -1, 1))
    return np.linalg.norm(got[:3, 3] - task[:3, 3]) < 1e-4 and angle < 1e-3


def read_tasks(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    return [pose([r[c] for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]) for r in d]


def sampled_tasks(fix, bases, seed):
    """FK tasks of random joints from each of `bases` ((x, y, yaw, n)), world frame."""
    rows = ["id,x,y,z,qw,qx,qy,qz"]
    for k, (x, y, yaw, n) in enumerate(bases):
        arm = os.path.join(tmp, f"arm{k}.csv")
        run("sample", "--robot", "panda", "--poses", str(n), "--seed", str(seed + k), "--out", arm, *fix)
        d = np.genfromtxt(arm, delimiter=",", names=True, dtype=None, encoding=None)
        for r in d:
            t = base(x, y, yaw, 0.0) @ pose([r[c] for c in ("x", "y", "z", "qw", "qx", "qy", "qz")])
            w = np.sqrt(max(0.0, 1 + np.trace(t[:3, :3]))) / 2
            m = t[:3, :3]
            qx = np.copysign(np.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
            qy = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
            qz = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
            vals = [t[0, 3], t[1, 3], t[2, 3], w, qx, qy, qz]
            rows.append(f"{r['id']}_{k}," + ",".join(repr(float(v)) for v in vals))
    path = os.path.join(tmp, "tasks.csv")
    with open(path, "w") as f:
        f.write("\n".join(rows) + "\n")
    return path


def build_map(name, *args):
    out = os.path.join(tmp, name)
    _, wall = run("reach", "--robot", "panda", "--resolution", "0.05", "--quiet", "--out", out, *args)
    return out, wall


def brute(tasks_path, map_path, region, step, yaw_steps, extra=(), mount_z=0.0):
    """Every candidate confirmed (brute force, with the vote's score beside), and the
    default placement (`--confirm 10 --climb 8`) in `placed.npz`."""
    out = os.path.join(tmp, "brute.npz")
    args = ["place", "--robot", "panda", "--tasks", tasks_path, "--map", map_path, "--region", region,
            "--step", str(step), "--yaw-steps", str(yaw_steps), "--quiet", *extra]
    if mount_z:
        args += ["--mount", f"0,0,{mount_z},1,0,0,0"]
    run(*args, "--out", os.path.join(tmp, "placed.npz"))
    n = np.load(os.path.join(tmp, "placed.npz"))["score"].size
    _, wall = run(*args, "--out", out, "--confirm", str(n), "--climb", "0")
    return np.load(out), wall, n


def quality(label, d, tasks, placed, mount_z=0.0):
    """A brute-force row: `d` every candidate confirmed, `placed` the default run
    (the vote's top 10 confirmed, then the climb)."""
    cand, conf, score, est = d["candidates"], d["confirmed"], d["candidate_score"], d["candidate_estimate"]
    qs = d["candidate_q"]
    graded = np.array([np.mean([judged(qs[i, t], base(*cand[i][:3], 0.0, mount_z), tasks[t])
                                for t in range(len(tasks))]) for i in range(len(cand))])
    assert np.all(graded <= conf + 1e-12), "the judge refused a solution antik called reached"
    top = np.argsort(-score, kind="stable")[:10]
    vote_best = top[np.argmax(conf[top])]
    sorted_conf = np.sort(graded)[::-1]

    def rank(share):
        return 1 + int(np.sum(graded > share + 1e-12))

    p = np.load(placed)
    b = p["candidates"][0]
    got = np.mean([judged(p["q"][t], base(*b[:3], 0.0, mount_z), tasks[t]) for t in range(len(tasks))])
    gap = np.abs(graded[top] - est[top])
    print(f"| {label} | {len(cand)} | {len(tasks)} | {sorted_conf[0]:.2f} ({sorted_conf[1]:.2f}, "
          f"{sorted_conf[2]:.2f}) | {graded[vote_best]:.2f} (rank {rank(graded[vote_best])}) | "
          f"{got:.2f} (rank {rank(got)}; {len(p['confirmed'])} bases confirmed) | "
          f"{gap.mean() * 100:.1f} / {gap.max() * 100:.1f} / {np.mean(graded[top] - est[top]) * 100:+.1f} |")


def main():
    print("**Building and inverting the 5 cm Panda map**\n")
    m5, wall5 = build_map("panda5.npz")
    inv = [run("invert", "--map", m5, "--out", os.path.join(tmp, "inv.npz"), "--quiet")[1]
           for _ in range(3)]
    n_inv = np.load(os.path.join(tmp, "inv.npz"))["base"].shape[0]
    print("| map (`antik reach --resolution 0.05`) | inverse entries | `antik invert` (median of 3) |")
    print("|---|---|---|")
    print(f"| {wall5:.1f} s | {n_inv} | {statistics.median(inv):.2f} s ({', '.join(f'{v:.2f}' for v in inv)}) |\n")

    print("**The vote over 10 000 candidates for 50 task poses** (50 × 50 × 4 yaw, the shelf grasps)\n")
    votes, loads = [], []
    for _ in range(5):
        p, _ = run("place", "--robot", "panda", "--tasks", GRASPS, "--map", m5, "--region",
                   "-1.225,1.225,-1.225,1.225", "--step", "0.05", "--yaw-steps", "4", "--confirm", "1",
                   "--mount", "0,0,0.35,1,0,0,0", "--out", os.path.join(tmp, "v.npz"))
        s = re.search(r"(\d+) candidates.*map ([\d.]+) s, vote ([\d.]+) s", p.stderr)
        assert s and s.group(1) == "10000", p.stderr
        loads.append(float(s.group(2)))
        votes.append(float(s.group(3)))
    print("| candidates × tasks | vote (median of 5) | reading the map (median of 5) |")
    print("|---|---|---|")
    print(f"| 10 000 × 50 | {statistics.median(votes) * 1e3:.0f} ms ({', '.join(f'{v * 1e3:.0f}' for v in votes)}) "
          f"| {statistics.median(loads) * 1e3:.0f} ms |\n")

    print("**Against brute force** (IK of every task at every base of the grid; graded by Franka's DH table)\n")
    print("| arm, tasks | bases | tasks | brute force's best (2nd, 3rd) | the vote's top 10, confirmed: best (its rank "
          "in brute force) | with the climb (default) | vote's estimate at its top 10: mean / max / mean signed gap "
          "(points) |")
    print("|---|---|---|---|---|---|---|")
    free = sampled_tasks([], [(0.6, -0.2, 0.0, 30), (0.9, 0.1, 0.0, 20)], 7)
    d, wall, n = brute(free, m5, "0.2,1.2,-0.7,0.5", 0.1, 8)
    quality("Panda, 30 + 20 tasks from two bases", d, read_tasks(free), os.path.join(tmp, "placed.npz"))
    m5f, _ = build_map("panda5f.npz", "--fix", "1=0")
    held = sampled_tasks(["--fix", "1=0"], [(0.7, -0.3, np.pi / 2, 40)], 5)
    d, wall_h, n_h = brute(held, m5f, "0.2,1.2,-0.8,0.2", 0.1, 8, ["--fix", "1=0"])
    quality("Panda, joint 1 held at 0, 40 tasks from one base", d, read_tasks(held),
            os.path.join(tmp, "placed.npz"))
    print()
    print("**The shelf** (50 grasps, the Panda on a mobile base 35 cm up, the shelf and the floor; "
          "collision-aware)\n")
    p, _ = run("place", "--robot", "panda", "--tasks", GRASPS, "--map", m5, "--region", "-0.3,0.6,-0.8,0.8",
               "--yaw-steps", "8", "--mount", "0,0,0.35,1,0,0,0", *SHELF, "--out", os.path.join(tmp, "s.npz"))
    s = re.search(r"(\d+) candidates \((\d+) blocked.*vote ([\d.]+) s, confirmation of (\d+) by IK ([\d.]+) s.*"
                  r"best base x ([-\d.]+) y ([-\d.]+) yaw ([-\d.]+).*: ([\d.]+) % of 50 tasks confirmed "
                  r"\(the vote's estimate ([\d.]+) %\)", p.stderr)
    d, wall_s, n_s = brute(GRASPS, m5, "-0.3,0.6,-0.8,0.8", 0.05, 8, SHELF, mount_z=0.35)
    shares = d["confirmed"]
    print("| candidates | vote | confirmation of the top 10 | best base (x, y, yaw) | confirmed | vote's estimate "
          "| brute force: bases ≥ 95 % / best / time |")
    print("|---|---|---|---|---|---|---|")
    print(f"| {s.group(1)} | {float(s.group(3)) * 1e3:.0f} ms | {float(s.group(5)):.2f} s | "
          f"{s.group(6)}, {s.group(7)}, {s.group(8)} | {s.group(9)} % | {s.group(10)} % | "
          f"{int(np.sum(shares >= 0.95))} of {n_s} / {shares.max() * 100:.0f} % / {wall_s:.0f} s |")


if __name__ == "__main__":
    main()
