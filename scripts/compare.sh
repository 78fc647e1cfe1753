#!/usr/bin/env bash
# Byte-for-byte comparison of `antik solve` (and of sample, path, render --plan,
# view, reach and place) between this build and another (BASE: a
# binary, or REF: a commit to build in a worktree) on every option set the README
# documents, on several arms. Prints one line per case and a summary; exits 1 if
# any output differs.
# Usage: BASE=path/to/antik scripts/compare.sh   or   REF=78476f7 scripts/compare.sh
set -euo pipefail
cd "$(dirname "$0")/.."
A=${ANTIK:-target/release/antik}
if [ -z "${BASE:-}" ]; then
    REF=${REF:?set BASE=path/to/antik or REF=commit}
    wt=$(mktemp -d)
    git worktree add -q --detach "$wt" "$REF"
    (cd "$wt" && cargo build --release -q)
    BASE="$wt/target/release/antik"
fi
N=${N:-300}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
same=0; diff=0
case_() { # name robot poses extra...
    local name=$1 robot=$2 poses=$3; shift 3
    local ext=${EXT:-csv}
    "$A" solve --robot "$robot" --poses "$poses" --out "$dir/a.$ext" --backend cpu --quiet "$@" 2> "$dir/a.err" || echo "exit $?" >> "$dir/a.err"
    "$BASE" solve --robot "$robot" --poses "$poses" --out "$dir/b.$ext" --backend cpu --quiet "$@" 2> "$dir/b.err" || echo "exit $?" >> "$dir/b.err"
    if cmp -s "$dir/a.$ext" "$dir/b.$ext"; then
        same=$((same + 1)); printf 'same    %-12s %s %s\n' "$robot" "$name" "$*"
    else
        diff=$((diff + 1)); printf 'DIFFERS %-12s %s %s\n' "$robot" "$name" "$*"
    fi
}
for r in puma560 kr5 ur5 panda lwr4 data/robots/puma560.urdf; do
    tag=$(basename "$r" | tr . _)
    "$A" sample --robot "$r" --poses "$N" --seed 5 --joints --out "$dir/p_$tag.csv"
    # Seeds 0.1-0.3 rad from the sampled joints, inside the limits: the seed columns.
    python3 - "$dir/p_$tag.csv" "$dir/s_$tag.csv" "$r" "$A" <<'PY'
import csv, random, subprocess, sys, json
src, dst, robot, antik = sys.argv[1:5]
rows = list(csv.DictReader(open(src)))
n = sum(1 for k in rows[0] if k[0] == 'q' and k[1:].isdigit())
random.seed(3)
out = open(dst, 'w', newline='')
w = csv.writer(out)
w.writerow(['id', 'x', 'y', 'z', 'qw', 'qx', 'qy', 'qz'] + [f'seed{k}' for k in range(1, n + 1)])
for r in rows:
    q = [float(r[f'q{k}']) for k in range(1, n + 1)]
    s = [v + random.choice([-1, 1]) * random.uniform(0.1, 0.3) for v in q]
    w.writerow([r['id'], r['x'], r['y'], r['z'], r['qw'], r['qx'], r['qy'], r['qz']] + s)
PY
    p="$dir/p_$tag.csv"; s="$dir/s_$tag.csv"
    case_ whole "$r" "$p"
    case_ solutions8 "$r" "$p" --solutions 8
    case_ all "$r" "$p" --solutions all
    case_ margin "$r" "$p" --prefer margin
    case_ manipulability "$r" "$p" --prefer manipulability
    case_ tol "$r" "$p" --tol 1e-4,1e-4,1e-4,1e-3,1e-3,inf
    case_ position-only "$r" "$p" --position-only
    case_ refine-none "$r" "$p" --refine none --max-iter 8
    case_ random "$r" "$p" --starts random
    case_ seeds "$r" "$s"
    case_ closest "$r" "$s" --prefer closest
    case_ closest-toward0 "$r" "$s" --prefer closest --toward 0
    case_ closest-position-only "$r" "$s" --prefer closest --position-only
    EXT=jsonl case_ jsonl-solutions4 "$r" "$p" --solutions 4
    EXT=npy case_ npy "$r" "$p"
    case_ trajectory "$r" "$s" --trajectory
    # --resume: this build interrupted (--strict stops at an invalid row appended),
    # its partial cut to half, resumed; against the other build's whole run.
    for ext in csv npy; do
        { cat "$p"; echo "bad,0,1,2,zz,1,0,0,0"; } > "$dir/bad.csv"
        rm -f "$dir/r.$ext"
        "$A" solve --robot "$r" --poses "$dir/bad.csv" --out "$dir/r.$ext" --backend cpu --quiet --strict --batch 64 2> /dev/null || true
        size=$(stat -c %s "$dir/r.$ext.partial")
        truncate -s $((size / 2)) "$dir/r.$ext.partial"
        "$A" solve --robot "$r" --poses "$p" --out "$dir/r.$ext" --backend cpu --quiet --resume --batch 64
        "$BASE" solve --robot "$r" --poses "$p" --out "$dir/b.$ext" --backend cpu --quiet
        if cmp -s "$dir/r.$ext" "$dir/b.$ext"; then
            same=$((same + 1)); printf 'same    %-12s resume-%s\n' "$r" "$ext"
        else
            diff=$((diff + 1)); printf 'DIFFERS %-12s resume-%s\n' "$r" "$ext"
        fi
    done
done
# The other commands: every output file compared byte for byte (and the exit code).
same_files() { # name file-a file-b
    if cmp -s "$2" "$3"; then
        same=$((same + 1)); printf 'same    %s\n' "$1"
    else
        diff=$((diff + 1)); printf 'DIFFERS %s\n' "$1"
    fi
}
both() { # name ext args... (OUT stands for the output file)
    local name=$1 ext=$2; shift 2
    local a=() b=()
    for x in "$@"; do a+=("${x//OUT/$dir/ca.$ext}"); b+=("${x//OUT/$dir/cb.$ext}"); done
    rm -f "$dir/ca.$ext" "$dir/cb.$ext"
    local rc=0
    "$A" "${a[@]}" > "$dir/ca.out" 2>&1 || rc=$?
    echo "exit $rc" >> "$dir/ca.out"
    rc=0
    "$BASE" "${b[@]}" > "$dir/cb.out" 2>&1 || rc=$?
    echo "exit $rc" >> "$dir/cb.out"
    # The messages name the output: the same name in both.
    sed -i "s|$dir/ca\.|OUT.|g" "$dir/ca.out"
    sed -i "s|$dir/cb\.|OUT.|g" "$dir/cb.out"
    same_files "$name (exit, messages)" "$dir/ca.out" "$dir/cb.out"
    [ -e "$dir/ca.$ext" ] || [ -e "$dir/cb.$ext" ] && same_files "$name" "$dir/ca.$ext" "$dir/cb.$ext"
    return 0
}
for r in ur5 puma560; do
    both "sample $r" csv sample --robot $r --poses 40 --seed 11 --joints --out OUT
    both "sample $r near-limit" csv sample --robot $r --poses 40 --seed 12 --near-limit 2 --out OUT
    "$A" sample --robot $r --poses 30 --seed 13 --out "$dir/w_$r.csv"
    w="$dir/w_$r.csv"
    both "path $r" csv path --robot $r --poses "$w" --out OUT
    both "path $r linf" csv path --robot $r --poses "$w" --cost linf --out OUT
    both "path $r weighted" csv path --robot $r --poses "$w" --cost weighted --weights 1,2,1,1,1,1 --out OUT
    both "path $r state" csv path --robot $r --poses "$w" --state-cost margin=1,manipulability=0.5 --out OUT
    both "path $r free axis" csv path --robot $r --poses "$w" --free-axis z --free-range -0.5,0.5 --free-step 0.25 --out OUT
    both "path $r jump free" csv path --robot $r --poses "$w" --jump-cost free --start 0,0,0,0,0,0 --out OUT
    both "path $r bad cost" csv path --robot $r --poses "$w" --cost l3 --out OUT
    "$A" path --robot $r --poses "$w" --out "$dir/plan_$r.csv" 2> /dev/null
    both "render --plan $r" svg render --robot $r --plan "$dir/plan_$r.csv" --out OUT
    both "view --path $r" html view --robot $r --path "$dir/plan_$r.csv" --out OUT
    "$A" solve --robot $r --poses "$w" --solutions 2 --backend cpu --quiet --out "$dir/sol_$r.csv"
    "$A" solve --robot $r --poses "$w" --solutions 2 --backend cpu --quiet --out "$dir/sol_$r.jsonl"
    both "view --solutions csv $r" html view --robot $r --solutions "$dir/sol_$r.csv" --poses "$w" --out OUT
    both "view --solutions jsonl $r" html view --robot $r --solutions "$dir/sol_$r.jsonl" --out OUT
    both "reach $r" npz reach --robot $r --resolution 0.25 --orientations 4 --backend cpu --quiet --out OUT
    "$A" reach --robot $r --resolution 0.25 --orientations 4 --backend cpu --quiet --out "$dir/map_$r.npz"
    head -6 "$w" > "$dir/t_$r.csv"
    both "place $r" npz place --robot $r --tasks "$dir/t_$r.csv" --map "$dir/map_$r.npz" --region -0.4,0.4,-0.4,0.4 --step 0.2 --yaw-steps 4 --z-range 0,0.2,0.1 --backend cpu --quiet --out OUT
    both "place $r bad z-range" npz place --robot $r --tasks "$dir/t_$r.csv" --map "$dir/map_$r.npz" --region -0.4,0.4,-0.4,0.4 --z-range 1,0,0.1 --out OUT
    both "view --reach $r" html view --robot $r --reach "$dir/map_$r.npz" --out OUT
done
# Worlds: every bundled world file read, checked and solved among.
"$A" sample --robot panda --poses 40 --seed 14 --out "$dir/w_panda.csv"
for world in data/worlds/*.yml; do
    both "solve panda $(basename "$world")" csv solve --robot panda --poses "$dir/w_panda.csv" --spheres data/robots/panda_spheres.yml --world "$world" --backend cpu --quiet --out OUT
    both "clearance panda $(basename "$world")" csv clearance --robot panda --spheres data/robots/panda_spheres.yml --world "$world" --q 0,-0.3,0,-2.2,0,2,0.8
done
both "solve ur5 table_boxes" csv solve --robot ur5 --poses "$dir/w_ur5.csv" --spheres data/robots/ur5_spheres.yml --world data/worlds/table_boxes.yml --backend cpu --quiet --out OUT
printf 'cuboid:\n  flat: {dims: [1, 0, 1], pose: [0, 0, 0, 1, 0, 0, 0]}\n' > "$dir/bad_world.yml"
both "a world with a flat box" csv clearance --robot panda --spheres data/robots/panda_spheres.yml --world "$dir/bad_world.yml" --q 0,-0.3,0,-2.2,0,2,0.8
echo "$same same, $diff differ"
[ "$diff" -eq 0 ]
