#!/usr/bin/env bash
# The GPU checks to run once on a machine with a real GPU (for example the device
# machine some sessions are lent): the conformance tests with REQUIRE_GPU=1, the
# backend comparison and the GPU eval. Prints the adapter; writes figures to $OUT
# (or ./device-check) as JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${OUT:-device-check}"
mkdir -p "$out"
cargo build --release
REQUIRE_GPU=1 cargo test --release --test tests backends 2>&1 | tail -5
for p in 100 10000 100000; do
    ./target/release/antik bench --problems "$p" --iters 10 --repeat 3 --ants 20 --rank 3 --backend cpu --backend gpu --json > "$out/bench_$p.json"
    ./target/release/antik bench --problems "$p" --iters 10 --repeat 3 --ants 20 --rank 3 --backend cpu --backend gpu
done
./target/release/antik eval --robot puma560 --robot panda --poses 100000 --backend gpu --backend cpu --json > "$out/eval.json"
./target/release/antik eval --robot puma560 --robot panda --poses 100000 --backend gpu --backend cpu
./target/release/antik paper --preset tuned --seeds 20 --backend gpu --json > "$out/tuned_gpu.json"
