#!/usr/bin/env bash
# The C ABI's tables of docs/BENCHMARKS.md (release builds, this machine's threads):
# 1. the batch solve of the bundled 1000 PUMA 560 poses (and of a 10 000-pose file)
#    through antik_solve against antik::Solver in Rust, the same options, one thread,
#    seven rounds of the two interleaved, each the median of 21 solves: the ratio of
#    each round and their median;
# 2. antik_search_ik's timeout on an unreachable pose: 1000 calls at 5, 10 and 50 ms,
#    time / timeout (median, 99th percentile, largest), beside the machine's own
#    jitter: a fixed computation of about as long, timed as often.
# Usage: scripts/ffi_tables.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -q --release -p antik-ffi --example rust_solve
cargo build -q --release -p antik-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cc -O2 -std=c11 -D_POSIX_C_SOURCE=200809L -I crates/antik-ffi/include crates/antik-ffi/tests/c/bench.c \
    -o "$out/bench" -L target/release -lantik_ffi
export LD_LIBRARY_PATH=target/release
target/release/antik sample --robot puma560 --poses 10000 --seed 7 --out "$out/p10k.csv"
for poses in data/poses/puma560_1000.csv "$out/p10k.csv"; do
    for round in 1 2 3 4 5 6 7; do
        RAYON_NUM_THREADS=1 "$out/bench" solve "$poses" 21
        RAYON_NUM_THREADS=1 target/release/examples/rust_solve "$poses" 21
    done
done | tee "$out/solve.txt"
python3 - "$out/solve.txt" <<'PY'
import re, statistics, sys
rows = [re.match(r"(\w+) solve: (\d+) poses.* ([\d.]+) poses/s", l).groups() for l in open(sys.argv[1])]
for n in sorted({r[1] for r in rows}, key=int):
    c = [float(r[2]) for r in rows if r[1] == n and r[0] == "c"]
    rs = [float(r[2]) for r in rows if r[1] == n and r[0] == "rust"]
    ratios = [a / b for a, b in zip(c, rs)]
    print(f"| {n} | {statistics.median(c):.0f} | {statistics.median(rs):.0f} | "
          f"{statistics.median(ratios):.2f} ({', '.join(f'{r:.2f}' for r in ratios)}) |")
PY
for t in 0.005 0.01 0.05; do
    "$out/bench" timeout 1000 "$t"
    "$out/bench" jitter 1000 "$t"
done
