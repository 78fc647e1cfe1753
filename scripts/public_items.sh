#!/usr/bin/env bash
# Counts the public items of the library `antik` (the front door) as rustdoc lists
# them (target/doc/antik/all.html: types, functions, constants, modules' items) and
# their methods; `antik-core` (the engine, public but not a stable interface) apart.
# Usage: scripts/public_items.sh
set -euo pipefail
cd "$(dirname "$0")/.."
count() { # crate dir
    rm -rf "target/doc/$1"
    cargo doc --no-deps -q -p "$2" 2>/dev/null
    local items methods
    items=$(grep -o '<li><a href="[^"]*">[^<]*</a></li>' "target/doc/$1/all.html" | wc -l)
    # Inherent methods: those listed before a page's trait implementations.
    methods=$(DIR="target/doc/$1" python3 - <<'PY'
import glob, os, re
n = 0
for f in glob.glob(os.environ["DIR"] + "/**/*.html", recursive=True):
    s = open(f).read()
    cut = min([i for i in (s.find('id="trait-implementations"'), s.find('id="synthetic-implementations"'), len(s)) if i >= 0])
    n += len(re.findall(r'id="(?:method|tymethod)\.[a-z_0-9]+"', s[:cut]))
print(n)
PY
)
    echo "$items items, $methods methods"
}
echo "antik (the front door): $(count antik antik)"
echo "antik-core (the engine): $(count antik_core antik-core)"
echo "list them: cargo doc --no-deps --open, then 'All items'"
