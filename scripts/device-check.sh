#!/usr/bin/env bash
# The GPU checks to run once on a machine with a real GPU (for example the device
# machine some sessions are lent), in one short run: the conformance tests with
# REQUIRE_GPU=1, the `solve` bench per backend at N = 1 … 100 000 with the time
# split, the backend comparison of colony steps and the GPU eval. Prints the
# adapter; writes figures to $OUT (or ./device-check) as JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${OUT:-device-check}"
mkdir -p "$out"
cargo build --release
REQUIRE_GPU=1 cargo test --release --test tests backends 2>&1 | tail -5
A=./target/release/antik
$A bench --solve --sizes 1,100,10000,100000 --repeat 3 --backend cpu --backend gpu --json > "$out/bench_solve.json"
$A bench --solve --sizes 1,100,10000,100000 --repeat 3 --backend cpu --backend gpu
$A bench --problems 100000 --iters 10 --repeat 3 --ants 20 --rank 3 --backend cpu --backend gpu --json > "$out/bench_walk.json"
$A eval --robot puma560 --robot panda --poses 100000 --backend gpu --backend cpu --json > "$out/eval.json"
$A eval --robot puma560 --robot panda --poses 100000 --backend gpu --backend cpu
