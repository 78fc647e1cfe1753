#!/usr/bin/env bash
# Regenerates the measurements of docs/BENCHMARKS.md into OUTDIR (one file a table,
# each holding its command's output). Long: about an hour on 2 cores. Needs a
# release build, the Python package (pip install ./python) and, for the peers,
# pytracik and roboticstoolbox-python from PyPI; BASE=path/to/antik for the speed
# comparison with another build.
# Usage: PY=python3 BASE=... scripts/benchmarks.sh OUTDIR [TABLES...]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?OUTDIR}; shift
mkdir -p "$out"
A=target/release/antik
PY=${PY:-python3}
tables=("$@")
[ ${#tables[@]} -gt 0 ] || tables=(eval eval_gpu multi recall ablation speed partial prefer budget trajectory tracik tracik_modes rtb ray python memory bench_solve bench_walk bench_collision auto collision method)
run() { echo "\$ $*" ; "$@"; }
for t in "${tables[@]}"; do
  echo "== $t"
  case $t in
    eval) { for k in 1 2 3; do run $A eval --robot all --poses 5000 --json; done; run $A eval --robot data/robots/puma560.urdf --poses 5000; } > "$out/eval.txt" 2>&1 ;;
    eval_gpu) run $A eval --robot puma560 --robot panda --poses 1000 --backend gpu > "$out/eval_gpu.txt" 2>&1 ;;
    multi) run $A eval --robot puma560 --robot panda --robot ur5 --poses 300 --solutions 8 > "$out/multi.txt" 2>&1 ;;
    recall) { for seed in 1 7; do for v in "" "--starts random" "--hops false" "--starts random --hops false"; do
               run $A eval --robot puma560 --robot kr5 --robot irb140 --poses 400 --solutions all --recall 1000 --seed $seed $v; done; done; } > "$out/recall.txt" 2>&1 ;;
    ablation) RAYON_NUM_THREADS=1 run $PY scripts/ablation.py > "$out/ablation.txt" 2>&1 ;;
    speed) run env BASE="${BASE:?BASE}" scripts/speed.sh > "$out/speed.txt" 2>&1 ;;
    partial) RAYON_NUM_THREADS=1 run $PY scripts/partial.py 2000 > "$out/partial.txt" 2>&1 ;;
    prefer) RAYON_NUM_THREADS=1 run $PY scripts/prefer.py > "$out/prefer.txt" 2>&1 ;;
    budget) { RAYON_NUM_THREADS=1 run $PY scripts/budget.py; RAYON_NUM_THREADS=1 run $PY scripts/budget.py prefer-in-f 8; } > "$out/budget.txt" 2>&1 ;;
    trajectory) { for r in 0.1 0.25; do RAYON_NUM_THREADS=1 run $PY scripts/trajectory.py 1000 $r; done; RAYON_NUM_THREADS=1 run $PY scripts/trajectory.py feasible; } > "$out/trajectory.txt" 2>&1 ;;
    tracik) { for k in 1 2 3; do RAYON_NUM_THREADS=1 run $PY scripts/peer_tracik.py 5000 0.005; done; } > "$out/tracik.txt" 2>&1 ;;
    tracik_modes) RAYON_NUM_THREADS=1 run $PY scripts/peer_tracik_modes.py 500 > "$out/tracik_modes.txt" 2>&1 ;;
    rtb) { for r in puma560 panda; do run $PY scripts/peer_rtb.py $r 2000 "$out/rtb_$r.csv"
             for t in 1 2; do for k in 1 2 3; do RAYON_NUM_THREADS=$t run $A solve --robot $r --poses "$out/rtb_$r.csv" --out "$out/rtb_$r.solutions.csv" --backend cpu; done; done; done; } > "$out/rtb.txt" 2>&1 ;;
    ray) run $PY scripts/ray_throughput.py 120000 2 > "$out/ray.txt" 2>&1 ;;
    python) run $PY scripts/python_vs_cli.py > "$out/python.txt" 2>&1 ;;
    memory) run scripts/memory.sh > "$out/memory.txt" 2>&1 ;;
    bench_solve) run $A bench --solve --sizes 1,100,10000,100000 --repeat 3 --backend cpu --backend gpu > "$out/bench_solve.txt" 2>&1 ;;
    bench_walk) run $A bench --problems 10000 --iters 10 --ants 20 --rank 3 --backend cpu --backend gpu > "$out/bench_walk.txt" 2>&1 ;;
    bench_collision) { S="--spheres data/robots/panda_spheres.yml --world data/worlds/ten_boxes.yml"
             for t in 1 2; do RAYON_NUM_THREADS=$t run $A bench --solve --robot panda --sizes 10000 --repeat 3 --backend cpu $S; done
             run $A bench --solve --robot panda --sizes 10000 --repeat 3 --backend cpu $S --kernel-collision
             run $A bench --solve --robot panda --sizes 1000 --repeat 3 --backend gpu $S
             run $A bench --solve --robot panda --sizes 1000 --repeat 3 --backend gpu $S --kernel-collision; } > "$out/bench_collision.txt" 2>&1 ;;
    auto) run scripts/auto_backend.sh > "$out/auto.txt" 2>&1 ;;
    collision) run $PY scripts/collision_tables.py > "$out/collision.txt" 2>&1 ;;
    method) run $PY scripts/method_tables.py > "$out/method.txt" 2>&1 ;;
  esac
done
