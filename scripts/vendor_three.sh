#!/usr/bin/env bash
# Re-makes crates/antik/assets/view/three-0.188.0.min.js, the copy of three.js that
# `antik view` embeds in its pages: three 0.188.0 and its OrbitControls from the npm
# registry, bundled by esbuild 0.28.2 into one minified script that defines the
# global `THREE` (a page then needs no module loader and no network). The licence
# is copied beside it. Run from anywhere; needs node and npm.
set -euo pipefail
out="$(cd "$(dirname "$0")/.." && pwd)/crates/antik/assets/view"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y -q >/dev/null
npm install -q --no-audit --no-fund three@0.188.0 esbuild@0.28.2
cat > entry.js <<'JS'
export * from 'three';
export { OrbitControls } from 'three/addons/controls/OrbitControls.js';
JS
npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
    --legal-comments=none --outfile="$out/three-0.188.0.min.js"
cp node_modules/three/LICENSE "$out/THREE_LICENSE"
sha256sum "$out/three-0.188.0.min.js"
