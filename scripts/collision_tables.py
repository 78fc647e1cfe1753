#!/usr/bin/env python3
"""The collision-aware IK tables of docs/BENCHMARKS.md: for each bundled scene,
10 000 poses of random collision-free configurations (`antik sample --spheres
--world`; for the slot, those of 400 000 whose tool is behind the wall), solved without and with the collision model (success, the share of
plain answers that collide by `antik clearance`, poses/s on one thread, median of
3 runs); and the
colony against random multistart (`--starts random`) at equal per-pose time
budgets on the hard poses (those whose plain answer collides). Budgeted runs
repeat 3 times; the median success is reported. And on the same hard poses, by
colony iterations (`--max-iter`, deterministic), the colony and random starts with
the host's collision terms only and with the world in the kernel too
(`--kernel-collision`), success and poses/s (median of 3). Prints Markdown.
Usage: scripts/collision_tables.py   (ANTIK=target/release/antik; KERNEL_ONLY=1
prints the last table only, with one plain run a scene to find the hard poses)"""
import csv
import os
import re
import statistics
import subprocess
import tempfile

ANTIK = os.environ.get("ANTIK", "target/release/antik")
ENV = dict(os.environ, RAYON_NUM_THREADS="1")
ROBOTS = ["panda", "ur5"]
SCENES = ["table_boxes", "cubby", "ten_boxes", "slot"]
N = 10000
BUDGETS = [0.05, 0.2, 1.0]
ITERS = [1, 2, 4]
KERNEL_ONLY = os.environ.get("KERNEL_ONLY") == "1"
KERNEL = [("colony", []), ("random", []), ("colony", ["--kernel-collision"]), ("random", ["--kernel-collision"])]


def run(*args):
    return subprocess.run([ANTIK, *args], capture_output=True, text=True, check=True, env=ENV)


def scene(robot, world):
    return ["--spheres", f"data/robots/{robot}_spheres.yml", "--world", f"data/worlds/{world}.yml"]


def solve(robot, poses, out, *extra):
    """(converged, total, poses/s) from the summary line."""
    err = run("solve", "--robot", robot, "--poses", poses, "--out", out, *extra).stderr
    m = re.search(r"(\d+)/(\d+) converged .* ([\d.]+) poses/s", err)
    return int(m[1]), int(m[2]), float(m[3])


def colliding(robot, world, solutions):
    out = run("clearance", "--robot", robot, *scene(robot, world), "--joints", solutions).stdout
    return [r["row"] for r in csv.DictReader(out.splitlines()) if r["collision_free"] == "false"]


def subset(poses, rows, out):
    rows = set(rows)
    with open(poses) as f:
        lines = f.read().splitlines()
    with open(out, "w") as f:
        f.write("\n".join([lines[0]] + [l for i, l in enumerate(lines[1:], 1) if str(i) in rows]) + "\n")
    return len(rows)


tmp = tempfile.mkdtemp()
p = lambda name: os.path.join(tmp, name)
plain_rows, ablation_rows, kernel_rows = [], [], []


def kernel_table(robot, world, s, hard):
    """The hard poses by colony iterations, with and without the kernel's terms."""
    for it in ITERS if hard else []:
        cells = []
        for starts, k in KERNEL:
            reps = [solve(robot, p("hard.csv"), p("o.csv"), *s, "--starts", starts, "--max-iter", str(it), *k)
                    for _ in range(3)]
            cells.append(f"{100 * reps[0][0] / hard:.2f} %, {statistics.median(r[2] for r in reps):.0f}/s")
        kernel_rows.append(f"| {robot} | {world} | {hard} | {it} | " + " | ".join(cells) + " |")


for robot in ROBOTS:
    for world in SCENES:
        s = scene(robot, world)
        if world == "slot":
            # Targets behind the wall, reached through the slot: the collision-free
            # samples whose tool is past it (about 1 in 150 to 250 of them).
            run("sample", "--robot", robot, "--poses", str(40 * N), "--seed", "4", *s, "--out", p("all.csv"))
            with open(p("all.csv")) as f:
                lines = f.read().splitlines()
            x = lines[0].split(",").index("x")
            behind = [l for l in lines[1:] if float(l.split(",")[x]) > 0.44][:N]
            with open(p("poses.csv"), "w") as f:
                f.write("\n".join([lines[0]] + behind) + "\n")
        else:
            run("sample", "--robot", robot, "--poses", str(N), "--seed", "4", *s, "--out", p("poses.csv"))
        runs = [solve(robot, p("poses.csv"), p("plain.csv")) for _ in range(1 if KERNEL_ONLY else 3)]
        ok0, n, r0 = runs[0][0], runs[0][1], statistics.median(r[2] for r in runs)
        bad = colliding(robot, world, p("plain.csv"))
        hard = subset(p("poses.csv"), bad, p("hard.csv"))
        if KERNEL_ONLY:
            kernel_table(robot, world, s, hard)
            continue
        runs = [solve(robot, p("poses.csv"), p("aware.csv"), *s) for _ in range(3)]
        ok1, r1 = runs[0][0], statistics.median(r[2] for r in runs)
        still = colliding(robot, world, p("aware.csv"))
        plain_rows.append(
            f"| {robot} | {world} | {100 * ok0 / n:.2f} % | {100 * len(bad) / n:.1f} % | {r0:.0f} "
            f"| {100 * ok1 / n:.2f} % | {len(still)} | {r1:.0f} | {r1 / r0:.2f} |")
        if hard == 0:
            continue
        cells = []
        for b in [None] + BUDGETS:
            for starts in ["colony", "random"]:
                extra = [*s, "--starts", starts] + ([] if b is None else ["--budget-ms", str(b)])
                reps = [solve(robot, p("hard.csv"), p("o.csv"), *extra)[0] for _ in range(1 if b is None else 3)]
                cells.append(f"{100 * statistics.median(reps) / hard:.2f} %")
        ablation_rows.append(f"| {robot} | {world} | {hard} | " + " | ".join(cells) + " |")
        kernel_table(robot, world, s, hard)

if not KERNEL_ONLY:
    print(f"## Collision-aware IK on the bundled scenes ({N} collision-free poses, 1 thread)\n")
    print("| robot | scene | plain: converged | plain answers that collide | plain poses/s "
          "| with `--spheres --world`: converged (collision-free) | answers that collide | poses/s | speed ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(plain_rows))
    print("\n## Colony or random multistart on the hard poses (plain answer collides), "
          "converged collision-free\n")
    head = ["unbounded"] + [f"{b} ms a pose" for b in BUDGETS]
    print("| robot | scene | hard poses | " + " | ".join(f"{h}: colony | {h}: random" for h in head) + " |")
    print("|---|---|---|" + "---|" * (2 * len(head)))
    print("\n".join(ablation_rows))
print("\n## The world in the kernel, by colony iterations, on the hard poses "
      "(converged collision-free, poses/s)\n")
print("| robot | scene | hard poses | iterations | colony | random | colony, world in the kernel "
      "| random, world in the kernel |")
print("|---|---|---|---|---|---|---|---|")
print("\n".join(kernel_rows))
