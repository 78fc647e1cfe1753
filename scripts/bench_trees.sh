#!/usr/bin/env bash
# Several targets on the vendor trees of example-robot-data: `antik sample --target`
# makes 5000 rows a case (seed 3), `antik solve` solves them on one thread, whole
# process (reading, solving, writing), median of RUNS runs. Prints one line a case:
# success (every target within 1e-5 m and 1e-4 rad, every joint inside its limits)
# and rows/s. EXTRA is passed to every solve (the ablation: `--starts random`,
# `--chain-groups false`).
# Usage: ANTIK_ROBOT_DATA=…/robots [RUNS=5] [EXTRA=…] scripts/bench_trees.sh
set -euo pipefail
cd "$(dirname "$0")/.."
A=${ANTIK:-target/release/antik}
R=${ANTIK_ROBOT_DATA:?set ANTIK_ROBOT_DATA to the robots folder of example-robot-data}
RUNS=${RUNS:-5}
ROWS=${ROWS:-5000}
dir=${DIR:-$(mktemp -d)}
G1="--target left_rubber_hand --target right_rubber_hand --target left_ankle_roll_link --target right_ankle_roll_link"
cases=(
    "baxter|baxter_description/urdf/baxter.urdf|--target left_gripper --target right_gripper|"
    "baxter-rel|baxter_description/urdf/baxter.urdf|--target right_gripper@left_gripper|"
    "pr2|pr2_description/urdf/pr2.urdf|--target l_gripper_tool_frame --target r_gripper_tool_frame|"
    "g1|g1_description/urdf/g1_29dof_rev_1_0.urdf|$G1|"
    "g1-floating|g1_description/urdf/g1_29dof_rev_1_0.urdf|$G1 --floating-base|--floating-base"
    "allegro|allegro_hand_description/urdf/allegro_right_hand.urdf|--target-position link_3.0_tip --target-position link_7.0_tip --target-position link_11.0_tip --target-position link_15.0_tip|"
)
for c in "${cases[@]}"; do
    IFS='|' read -r name urdf sample solve <<< "$c"
    f="$dir/$name.csv"
    [ -f "$f" ] || "$A" sample --robot "$R/$urdf" $sample --poses "$ROWS" --seed 3 --out "$f"
    times=()
    for _ in $(seq "$RUNS"); do
        /usr/bin/time -f %e -o "$dir/time" env RAYON_NUM_THREADS=1 "$A" solve --robot "$R/$urdf" \
            --poses "$f" --out "$dir/$name.out.csv" --quiet $solve ${EXTRA:-}
        times+=("$(tail -1 "$dir/time")")
    done
    mid=$(( (RUNS + 1) / 2 ))
    med=$(printf '%s\n' "${times[@]}" | sort -g | sed -n "${mid}p")
    ok=$(awk -F, 'NR > 1 && $6 == "ok" {k++} END {print k + 0}' "$dir/$name.out.csv")
    printf '%-12s success %6.2f %%  %8.0f rows/s  (median %s s of %s)\n' "$name" \
        "$(echo "100 * $ok / $ROWS" | bc -l)" "$(echo "$ROWS / $med" | bc -l)" "$med" "$RUNS"
done
