#!/usr/bin/env python3
"""The tables of docs/METHOD.md, regenerated: `antik paper` for the preset `paper`
(sequential and synchronous, with the gaps' overrides), `tuned` and each of its
departures undone, over the seeds the tables name; and the solve colony's α, by
`antik eval`. Prints Markdown.
Usage: scripts/method_tables.py   (ANTIK=target/release/antik)"""
import json
import os
import subprocess

ANTIK = os.environ.get("ANTIK", "target/release/antik")


def paper(*args):
    out = subprocess.run([ANTIK, "paper", "--json", *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def at(r, it):
    return next(c for c in r["checkpoints"] if c["iteration"] == it)


def fmt(v):
    return f"{v:.4f}" if v < 100 else f"{v:.1f}"


print("## Reproduction of §3: `antik paper` (10 seeds)\n")
r = paper()
print("| iteration | paper ‖A−T‖₁ | paper s | antik `paper` median | min | max | s (median) |")
print("|---|---|---|---|---|---|---|")
for it, (pe, ps) in zip([100, 400, 700, 1000], [(0.0977, 0.38), (0.0921, 0.82), (0.0890, 1.77), (0.0890, 2.42)]):
    c = at(r, it)
    print(f"| {it} | {pe} | {ps} | {c['median']:.2f} | {c['min']:.2f} | {c['max']:.2f} | {c['seconds']:.4f} |")
b = r["best"]
print(f"\nbest of the 10: {b['error']:.4f} at θ2..θ5 = ({', '.join(f'{t:.4f}' for t in b['theta'])}) (seed {b['seed']})\n")

print("## The gaps (10 seeds; median at 100 / 1000 iterations)\n")
print("| literal method with | sequential | synchronous (`paper-sync`) |")
print("|---|---|---|")
for name, extra, sync in [
    ("τ0 = 0.01, σ = range/4 (the presets)", [], True),
    ("`--tau0 0.1`", ["--tau0", "0.1"], False),
    ("`--tau0 1`", ["--tau0", "1"], True),
    ("σ = range/8", ["--nc-sigma", "0.125", "--f-sigma", "0.125", "--q-sigma", "0.125"], True),
    ("σ = range/2", ["--nc-sigma", "0.5", "--f-sigma", "0.5", "--q-sigma", "0.5"], False),
]:
    s = paper(*extra)
    cell = f"{at(s, 100)['median']:.2f} / {at(s, 1000)['median']:.2f}"
    if sync:
        y = paper("--preset", "paper-sync", *extra)
        cell2 = f"{at(y, 100)['median']:.2f} / {at(y, 1000)['median']:.2f}"
    else:
        cell2 = ""
    print(f"| {name} | {cell} | {cell2} |")

print("\n## `tuned` and its departures undone (20 seeds; median at 100 / 400 / 1000)\n")
print("| departure | override that undoes it | @100 | @400 | @1000 |")
print("|---|---|---|---|---|")
rows = [
    ("(tuned as is)", []),
    ("200 ants a group (paper: 20)", ["--ants", "20"]),
    ("  … with the paper's single depositing ant", ["--ants", "20", "--rank", "3"]),
    ("rank-based deposits by the 10 best", ["--rank", "1"]),
    ("synchronous walks", ["--walk", "sequential"]),
    ("Gray code mapped on the limits: plain range", ["--encoding", "range"]),
    ("  … the paper's encoding", ["--encoding", "paper"]),
    ("positional pheromone", ["--positional", "false"]),
    ("no local update", ["--local-update", "true"]),
    ("row evaporation in the global update", ["--evaporate-rows", "false"]),
    ("pheromone bounds [0.02, 1]", ["--bounds", "none"]),
    ("τ0 = 1", ["--tau0", "0.01"]),
    ("(kept from the paper) group-best reinforcement", ["--elitist", "true"]),
    ("(not used) relative encoding", ["--relative", "true"]),
]
for name, extra in rows:
    t = paper("--preset", "tuned", "--seeds", "20", *extra)
    cells = " | ".join(fmt(at(t, it)["median"]) for it in (100, 400, 1000))
    print(f"| {name} | `{' '.join(extra)}` | {cells} |")
t = paper("--preset", "tuned", "--seeds", "20")
c = at(t, 1000)
print(f"\ntuned, 20 seeds, at 1000: min {c['min']:.2e}, max {c['max']:.4f}; "
      f"best {t['best']['error']:.2e} (seed {t['best']['seed']}) at θ2..θ5 = "
      f"({', '.join(f'{v:.4f}' for v in t['best']['theta'])}); median run {c['seconds']:.3f} s")
t7 = at(t, 700)
print(f"tuned medians at 100/400/700/1000: {at(t,100)['median']:.4f} / {at(t,400)['median']:.4f} / {t7['median']:.4f} / {c['median']:.4f}")

print("\n## The solve colony's α\n")
for alpha in ["0.1", "0.8"]:
    out = subprocess.run([ANTIK, "eval", "--robot", "puma560", "--poses", "2000", "--alpha", alpha, "--json"],
                         capture_output=True, text=True, check=True)
    rep = json.loads(out.stdout)[0]
    print(f"--alpha {alpha}: success {100 * rep['success']:.2f} % of 2000 PUMA 560 poses")
