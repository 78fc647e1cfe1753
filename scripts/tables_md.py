#!/usr/bin/env python3
"""Markdown tables from the raw outputs that scripts/benchmarks.sh writes into OUTDIR
(for the ones whose commands print text or JSON rather than Markdown): eval (median
of 3 runs), recall, bench, TRAC-IK, Ray. Usage: scripts/tables_md.py OUTDIR"""
import json
import re
import statistics
import sys
from pathlib import Path

out = Path(sys.argv[1])


def sections(name):
    """The (command, text) pairs of one output file."""
    text = (out / name).read_text()
    parts = re.split(r"^\$ (.*)$", text, flags=re.M)
    return [(parts[i], parts[i + 1]) for i in range(1, len(parts), 2)]


def json_of(text):
    return json.loads(text[text.index("["):text.rindex("]") + 1])


def eval_table():
    runs = [json_of(t) for c, t in sections("eval.txt") if "--json" in c]
    print("| robot | success (1e-5, 1e-4 rad, in limits) | pos_err p50 / p99 | rot_err p50 / p99 (rad) "
          "| iterations p50 / p99 | poses/s (median of 3) |")
    print("|---|---|---|---|---|---|")
    for k, r in enumerate(runs[0]):
        rate = statistics.median(run[k]["poses_per_s"] for run in runs)
        print(f"| {r['robot']} | {100 * r['success']:.2f} % | {r['pos_err']['p50']:.1e} / {r['pos_err']['p99']:.1e} "
              f"| {r['rot_err']['p50']:.1e} / {r['rot_err']['p99']:.1e} "
              f"| {r['iterations']['p50']:.0f} / {r['iterations']['p99']:.0f} | {rate:,.0f} |")


def text_rows(name, first):
    """The whitespace-separated rows after a header line starting with `first`."""
    for cmd, text in sections(name):
        lines = text.splitlines()
        rows = []
        for i, l in enumerate(lines):
            if l.startswith(first):
                rows = [x.split() for x in lines[i + 1:] if x.strip() and not x.startswith(("antik:", "error:"))]
                break
        yield cmd, rows


def recall_table():
    res = {}
    for cmd, rows in text_rows("recall.txt", "robot"):
        seed = re.search(r"--seed (\d+)", cmd)[1]
        variant = ("random" if "--starts random" in cmd else "colony") + (", no hops" if "--hops false" in cmd else " + hops")
        for r in rows:
            res.setdefault(r[0], {}).setdefault(variant, {})[seed] = (r[1], r[3], r[6])
    variants = ["colony + hops", "random + hops", "colony, no hops", "random, no hops"]
    print("| robot | known branches a pose | " + " | ".join(f"{v}: recall seed 1 / 7; poses/s" for v in variants) + " |")
    print("|---|---|" + "---|" * len(variants))
    for robot, v in res.items():
        known = v["colony + hops"]["1"][0]
        cells = [f"{v[x]['1'][1]} / {v[x]['7'][1]}; {v[x]['1'][2]}" for x in variants]
        print(f"| {robot} | {known} | " + " | ".join(cells) + " |")


def plain(name, only=""):
    for cmd, text in sections(name):
        if only not in cmd:
            continue
        print(f"`{cmd}`\n\n```text")
        print("\n".join(l for l in text.splitlines() if l.strip() and "XDG_RUNTIME_DIR" not in l))
        print("```\n")


def tracik_table():
    rows = {}
    for _, text in sections("tracik.txt"):
        for l in text.splitlines():
            m = re.match(r"\| (.*?) \| ([\d.]+) % \| (\d+) \|", l)
            if m:
                rows.setdefault(m[1], []).append((float(m[2]), float(m[3])))
    print("| solver | success | poses/s (median of 3) |")
    print("|---|---|---|")
    for k, v in rows.items():
        print(f"| {k} | {statistics.median(x[0] for x in v):.2f} % | {statistics.median(x[1] for x in v):,.0f} |")


def ray_table():
    text = (out / "ray.txt").read_text()
    one = re.search(r"one process, 1 thread: ([\d,]+) poses/s", text)[1]
    print("| workers | poses/s (runs) | identical to one process |")
    print("|---|---|---|")
    print(f"| `Solver.solve`, one process, 1 thread | {one} | |")
    runs = {}
    for n, rate, same in re.findall(r"(\d+) actor\(s\), run \d+: ([\d,]+) poses/s .*identical to one process: (\w+)", text):
        runs.setdefault(n, []).append((rate, same))
    for n, v in runs.items():
        print(f"| {n} Ray actor(s) | {' / '.join(r for r, _ in v)} | {all(s == 'True' for _, s in v)} |")


for title, f in [("eval", eval_table), ("recall", recall_table), ("tracik", tracik_table), ("ray", ray_table)]:
    print(f"### {title}\n")
    try:
        f()
    except (OSError, KeyError, TypeError, ValueError, IndexError) as e:
        print(f"(missing: {e})")
    print()
for name in ["eval.txt", "eval_gpu.txt", "multi.txt", "rtb.txt", "bench_solve.txt", "bench_walk.txt", "bench_collision.txt"]:
    print(f"### {name}\n")
    try:
        plain(name, only=".urdf" if name == "eval.txt" else "")
    except OSError as e:
        print(f"(missing: {e})\n")
