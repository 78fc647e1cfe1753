#!/usr/bin/env bash
# Counts antik's public items as rustdoc lists them (target/doc/antik/all.html: types,
# functions, constants, modules' items) and their methods, for the library alone
# (--no-default-features --features gpu) and with the defaults (the `cli` reporting
# modules too). `internals` is not counted: it is not a stable interface.
# Usage: scripts/public_items.sh
set -euo pipefail
cd "$(dirname "$0")/.."
count() {
    rm -rf target/doc/antik
    cargo doc --no-deps -q "$@" 2>/dev/null
    local items methods
    items=$(grep -o '<li><a href="[^"]*">[^<]*</a></li>' target/doc/antik/all.html | wc -l)
    # Inherent methods: those listed before a page's trait implementations.
    methods=$(python3 - <<'PY'
import glob, re
n = 0
for f in glob.glob("target/doc/antik/**/*.html", recursive=True):
    s = open(f).read()
    cut = min([i for i in (s.find('id="trait-implementations"'), s.find('id="synthetic-implementations"'), len(s)) if i >= 0])
    n += len(re.findall(r'id="(?:method|tymethod)\.[a-z_0-9]+"', s[:cut]))
print(n)
PY
)
    echo "$items items, $methods methods"
}
echo "library alone (--no-default-features --features gpu): $(count --no-default-features --features gpu)"
echo "default features (gpu, cli):                          $(count)"
echo "list them: cargo doc --no-deps --open, then 'All items'"
