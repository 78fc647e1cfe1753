#!/usr/bin/env bash
# What `--backend auto` costs where there is no GPU device node: time and peak
# memory of `antik solve` on the bundled 1000 PUMA 560 poses with --backend cpu,
# auto, and auto made to ask the driver (ANTIK_PROBE_GPU=1), median of 3.
# Usage: scripts/auto_backend.sh   (ANTIK=target/release/antik)
set -euo pipefail
cd "$(dirname "$0")/.."
A=${ANTIK:-target/release/antik}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "| backend | wall s (median of 3) | peak MB | stderr lines |"
echo "|---|---|---|---|"
for mode in cpu auto probe; do
    ts=(); mem=0; lines=0
    for _ in 1 2 3; do
        b=$mode; env=()
        [ "$mode" = probe ] && { b=auto; env=(ANTIK_PROBE_GPU=1); }
        t0=$(date +%s.%N)
        out=$( { env "${env[@]}" /usr/bin/time -v "$A" solve --robot puma560 --poses data/poses/puma560_1000.csv --out "$dir/s.csv" --backend $b; } 2>&1 )
        t1=$(date +%s.%N)
        ts+=("$(echo "$t1 - $t0" | bc)")
        mem=$(echo "$out" | awk '/Maximum resident/ {print int($6 / 1024)}')
        # Lines that are neither /usr/bin/time's (tab-indented) nor antik's own.
        lines=$(echo "$out" | grep -v $'^\t' | grep -c -v '^antik: ' || true)
    done
    med=$(printf '%s\n' "${ts[@]}" | sort -g | sed -n 2p)
    echo "| $mode | $med | $mem | $lines |"
done
