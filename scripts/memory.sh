#!/usr/bin/env bash
# Peak memory of `antik solve` (/usr/bin/time -v, PUMA 560, CPU backend, default
# --batch 4096) on the bundled 1000 poses repeated to 200 000 and 1 000 000 rows,
# CSV in, CSV and .npy out: memory does not grow with the file.
# Usage: scripts/memory.sh   (ANTIK=target/release/antik)
set -euo pipefail
cd "$(dirname "$0")/.."
A=${ANTIK:-target/release/antik}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
src=data/poses/puma560_1000.csv
echo "| poses | CSV in, CSV out | CSV in, .npy out |"
echo "|---|---|---|"
for n in 200000 1000000; do
    head -1 "$src" > "$dir/p.csv"
    for _ in $(seq $((n / 1000))); do tail -n +2 "$src" >> "$dir/p.csv"; done
    row="| $n |"
    for ext in csv npy; do
        kb=$( { /usr/bin/time -v "$A" solve --robot puma560 --poses "$dir/p.csv" --out "$dir/s.$ext" --backend cpu --quiet; } 2>&1 | awk '/Maximum resident/ {print $6}')
        row="$row $((kb / 1024)) MB |"
    done
    echo "$row"
done
