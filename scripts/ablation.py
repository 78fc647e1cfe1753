#!/usr/bin/env python3
"""The colony ablation: `antik solve --starts colony` against `--starts random` (the
same kernel with uniform pheromone every iteration: random multistart with the same
local search), and optionally against another antik build (BASE=path/to/antik, for
example the pipeline before the memetic colony), on the same pose files.

Workloads: random reachable poses; near-limit poses (three joints within 0.5 % of a
limit); `--fix` with two joints held; unreachable targets (the best error reached
against the best any run found, including a dense search with 8x the ants); and
`--solutions 8` (distinct branches found per pose).

Usage: scripts/ablation.py [OUTDIR]   (ANTIK=target/release/antik, THREADS=1, BASE=,
ONLY=reach,limit,fix,far,multi to run some workloads)
Prints a Markdown table; every figure is a median of REPEAT runs (default 3).
"""
import csv
import os
import re
import statistics
import subprocess
import sys
import time
from collections import defaultdict

ANTIK = os.environ.get("ANTIK", "target/release/antik")
BASE = os.environ.get("BASE", "")
THREADS = os.environ.get("THREADS", "1")
REPEAT = int(os.environ.get("REPEAT", "3"))
OUT = sys.argv[1] if len(sys.argv) > 1 else "ablation-out"
ONLY = set(filter(None, os.environ.get("ONLY", "").split(",")))


def want(workload):
    return not ONLY or workload in ONLY
os.makedirs(OUT, exist_ok=True)
ENV = dict(os.environ, RAYON_NUM_THREADS=THREADS)


def sample(name, robot, n, *extra):
    path = os.path.join(OUT, f"{name}.csv")
    subprocess.run([ANTIK, "sample", "--robot", robot, "--poses", str(n), "--out", path, *extra],
                   check=True)
    return path


def solve(binary, robot, poses, out, extra):
    cmd = [binary, "solve", "--robot", robot, "--poses", poses, "--out", out,
           "--backend", "cpu", "--quiet", *extra]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=ENV)
    return time.perf_counter() - t0


LIMITS = {}


def limits(robot):
    """Joint limits of a built-in, from `antik robots --verbose` (4 decimals)."""
    if robot not in LIMITS:
        text = subprocess.run([ANTIK, "robots", "--verbose"], check=True,
                              capture_output=True, text=True).stdout
        cur = None
        for line in text.splitlines():
            if not line.startswith(" "):
                cur = line.split()[0]
                LIMITS[cur] = []
            else:
                m = re.search(r"limits \[(\S+), (\S+)\]", line)
                LIMITS[cur].append((float(m.group(1)), float(m.group(2))))
    return LIMITS[robot]


def read(out):
    rows = defaultdict(list)
    with open(out) as f:
        for r in csv.DictReader(f):
            rows[r["id"]].append(r)
    return rows


def inside(r, lim):
    return all(lo - 1e-4 <= float(r[f"q{k + 1}"]) <= hi + 1e-4 for k, (lo, hi) in enumerate(lim))


def err(r):
    return (float(r["pos_err"]) ** 2 + float(r["rot_err"]) ** 2) ** 0.5


def arm(binary, robot, poses, extra, tag):
    times, res = [], None
    for k in range(REPEAT):
        out = os.path.join(OUT, f"{tag}.csv")
        times.append(solve(binary, robot, poses, out, extra))
        res = read(out)
    n = len(res)
    lim = limits(robot)
    return {
        "n": n,
        "secs": statistics.median(times),
        "success": sum(any(r["converged"] == "true" for r in rs) for rs in res.values()) / n,
        "branches": statistics.mean(sum(r["converged"] == "true" for r in rs) for rs in res.values()),
        # Best error among the rows inside the joint limits (inf where none is).
        "best": {i: min([err(r) for r in rs if inside(r, lim)] or [float("inf")])
                 for i, rs in res.items()},
        "outside": sum(not inside(r, lim) for rs in res.values() for r in rs),
    }


def arms(robot, poses, extra, tag, base_extra=None):
    out = {
        "colony": arm(ANTIK, robot, poses, extra + ["--starts", "colony"], tag + "-colony"),
        "random": arm(ANTIK, robot, poses, extra + ["--starts", "random"], tag + "-random"),
    }
    if BASE:
        out["previous"] = arm(BASE, robot, poses, base_extra if base_extra is not None else extra,
                              tag + "-base")
    return out


def row(workload, res, metric):
    cells = []
    for name in ("colony", "random", "previous"):
        if name not in res:
            continue
        r = res[name]
        cells.append(f"{name}: {metric(r)}, {r['n'] / r['secs']:.0f} poses/s")
    print(f"| {workload} | " + " | ".join(cells) + " |")


def pct(r):
    return f"{100 * r['success']:.2f} %"


def main():
    print(f"antik: {ANTIK}; previous: {BASE or '(not run)'}; {THREADS} thread(s); "
          f"median of {REPEAT} runs")
    print()
    print("| workload | colony | random starts | previous pipeline |")
    print("|---|---|---|---|")
    for robot in ("puma560", "panda"):
        if want("reach"):
            p = sample(f"{robot}-reach", robot, 2000, "--seed", "11")
            row(f"{robot}: 2000 random reachable", arms(robot, p, [], f"{robot}-reach"), pct)
        if want("limit"):
            p = sample(f"{robot}-limit", robot, 2000, "--seed", "12", "--near-limit", "3")
            row(f"{robot}: 2000 near-limit (3 joints within 0.5 %)",
                arms(robot, p, [], f"{robot}-limit"), pct)
    fix = ["--fix", "1=0.2", "--fix", "5=0.4"]
    if want("fix"):
        p = sample("panda-fix", "panda", 2000, "--seed", "13", *fix)
        row("panda, joints 1 and 5 held (`--fix`): 2000 reachable",
            arms("panda", p, fix, "panda-fix"), pct)
    if want("far"):
        far()
    if want("multi"):
        p = sample("puma560-multi", "puma560", 300, "--seed", "15")
        res = arms("puma560", p, ["--solutions", "8"], "puma560-multi")
        row("puma560: 300 reachable, `--solutions 8`, distinct branches a pose", res,
            lambda r: f"{r['branches']:.2f}")


def far():
    # Unreachable: both arms run every iteration; the reference is the best error any
    # run reached, a dense search with 8x the ants included.
    p = sample("puma560-far", "puma560", 300, "--seed", "14", "--unreachable")
    res = arms("puma560", p, [], "puma560-far")
    dense = arm(ANTIK, "puma560", p, ["--starts", "random", "--ants", "64"], "puma560-far-dense")
    ref = {i: min([dense["best"][i]] + [r["best"][i] for r in res.values()]) for i in dense["best"]}

    def near(r):
        within = sum(r["best"][i] <= ref[i] * (1 + 1e-3) + 1e-9 for i in ref) / len(ref)
        excess = statistics.median(r["best"][i] / ref[i] - 1 for i in ref)
        return (f"{100 * within:.1f} % within 0.1 % of the best in-limit error found, "
                f"median excess {excess:.1e}, {r['outside']} rows outside the limits")

    row("puma560: 300 unreachable (1.2-2x the reach), best error", res, near)


if __name__ == "__main__":
    main()
