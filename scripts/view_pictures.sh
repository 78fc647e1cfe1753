#!/usr/bin/env bash
# Re-makes the README's pictures of `antik view`: docs/view_panda.png (the Panda's
# own meshes from example-robot-data, 30 sampled configurations, their targets)
# and docs/view_place.png (a placement at the shelf). Needs ANTIK_ROBOT_DATA
# (example-robot-data's robots folder), Chromium and `npm ci --prefix crates/antik-cli/tests/browser`.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${ANTIK_ROBOT_DATA:?set it to the robots folder of example-robot-data}"
cargo build --release -q --bin antik
A=target/release/antik
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
U="$ANTIK_ROBOT_DATA/panda_description/urdf/panda.urdf"
$A sample --robot "$U" --tip panda_hand_tcp --poses 30 --joints --seed 7 --out "$work/q.csv"
$A view --robot "$U" --tip panda_hand_tcp --solutions "$work/q.csv" --poses "$work/q.csv" \
    --package-path "example-robot-data=$ANTIK_ROBOT_DATA/.." --out "$work/panda.html"
node crates/antik-cli/tests/browser/shoot.mjs "$work/panda.html" docs/view_panda.png --frame 3 --size 900x560
$A reach --robot panda --resolution 0.1 --orientations 20 --out "$work/map.npz"
shelf=(--spheres data/robots/panda_spheres.yml --world data/worlds/shelf.yml)
$A place --robot panda --tasks data/poses/shelf_grasps.csv --map "$work/map.npz" \
    --region -0.3,0.6,-0.8,0.8 --yaw-steps 8 --mount 0,0,0.35,1,0,0,0 "${shelf[@]}" \
    --out "$work/places.npz" > /dev/null
$A view --robot panda --place "$work/places.npz" --poses data/poses/shelf_grasps.csv \
    "${shelf[@]}" --out "$work/place.html"
node crates/antik-cli/tests/browser/shoot.mjs "$work/place.html" docs/view_place.png --frame 12 --size 900x560
