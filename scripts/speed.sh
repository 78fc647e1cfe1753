#!/usr/bin/env bash
# Whole-process speed of `antik solve` on 5000 random reachable poses per built-in
# robot, one thread, this build against another (BASE=path/to/antik, for example a
# build of an older commit), runs interleaved, median of 3 wall times.
# Usage: BASE=/path/to/old/antik scripts/speed.sh [ROBOTS...]
set -euo pipefail
cd "$(dirname "$0")/.."
A=${ANTIK:-target/release/antik}
B=${BASE:-}
N=${N:-5000}
dir=$(mktemp -d)
robots=("$@")
[ ${#robots[@]} -gt 0 ] || robots=(paper puma560 stanford kr5 irb140 ur5 panda lwr4)
export RAYON_NUM_THREADS=${THREADS:-1}
wall() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N); echo "$t1 - $t0" | bc; }
med() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
printf '| robot | this build poses/s | success |%s\n' "${B:+ base poses/s | success | ratio |}"
for r in "${robots[@]}"; do
    $A sample --robot "$r" --poses "$N" --seed 21 --out "$dir/p.csv"
    ta=(); tb=()
    for _ in 1 2 3; do
        ta+=("$(wall $A solve --robot "$r" --poses "$dir/p.csv" --out "$dir/a.csv" --backend cpu --quiet)")
        [ -z "$B" ] || tb+=("$(wall $B solve --robot "$r" --poses "$dir/p.csv" --out "$dir/b.csv" --backend cpu --quiet)")
    done
    sa=$(grep -c ',true,' "$dir/a.csv" || true)
    a=$(echo "$N / $(med "${ta[@]}")" | bc)
    if [ -n "$B" ]; then
        sb=$(grep -c ',true,' "$dir/b.csv" || true)
        b=$(echo "$N / $(med "${tb[@]}")" | bc)
        printf '| %s | %s | %s/%s | %s | %s/%s | %.2f |\n' "$r" "$a" "$sa" "$N" "$b" "$sb" "$N" "$(echo "$a / $b" | bc -l)"
    else
        printf '| %s | %s | %s/%s |\n' "$r" "$a" "$sa" "$N"
    fi
done
rm -rf "$dir"
