#!/usr/bin/env bash
# The C ABI from C and C++: builds the library (dev profile), compiles the C and C++
# tests against it with the system cc and c++ (shared and static), runs them on the
# bundled PUMA 560 poses, and again under valgrind where it is installed: no leaks
# (definite, indirect or possible, but rayon's global pool threads), no invalid
# reads or writes. Exits non-zero on the first failure.
# Usage: crates/antik-ffi/tests/run.sh   (from anywhere)
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build -q --locked -p antik-ffi
lib=target/debug
inc=crates/antik-ffi/include
t=crates/antik-ffi/tests
poses=data/poses/puma560_1000.csv
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cc -O2 -Wall -Wextra -Werror -std=c11 -D_POSIX_C_SOURCE=200809L -I"$inc" "$t/c/solve.c" \
    -o "$out/solve_c" -L"$lib" -lantik_ffi -lm
cc -O2 -Wall -Wextra -Werror -std=c11 -D_POSIX_C_SOURCE=200809L -I"$inc" "$t/c/solve.c" \
    -o "$out/solve_static" "$lib/libantik_ffi.a" -lm -ldl -lpthread
cc -O2 -Wall -Wextra -Werror -std=c11 -I"$inc" "$t/c/trees.c" -o "$out/trees_c" -L"$lib" -lantik_ffi -lm
c++ -O2 -Wall -Wextra -Werror -std=c++17 -I"$inc" "$t/cpp/solve.cpp" \
    -o "$out/solve_cpp" -L"$lib" -lantik_ffi
# The README's example, as the README builds it (an rpath, no LD_LIBRARY_PATH).
cc -O2 -Wall -Wextra -Werror -std=c11 -I"$inc" crates/antik-ffi/examples/solve.c -o "$out/example" \
    -L"$lib" -lantik_ffi -lm -Wl,-rpath,"$PWD/$lib"
"$out/example" >/dev/null
cc -O2 -Wall -Wextra -Werror -std=c11 -I"$inc" crates/antik-ffi/examples/solve.c -o "$out/example_static" \
    "$lib/libantik_ffi.a" -lm -lpthread -ldl
"$out/example_static" >/dev/null
c++ -O2 -Wall -Wextra -Werror -std=c++17 -I"$inc" crates/antik-ffi/examples/solve.cpp -o "$out/example_cpp" \
    -L"$lib" -lantik_ffi -Wl,-rpath,"$PWD/$lib"
"$out/example_cpp" >/dev/null
export LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# Nothing of antik's on the host's standard error (a panic's text, a warning).
"$out/solve_c" "$poses" 2>"$out/stderr" || { cat "$out/stderr" >&2; exit 1; }
if grep -v '^FAIL\|checks failed' "$out/stderr" | grep -q .; then
    echo "antik wrote to the host's standard error:" >&2
    cat "$out/stderr" >&2
    exit 1
fi
"$out/solve_static" "$poses" 200
"$out/trees_c"
"$out/solve_cpp" "$poses"
if command -v valgrind >/dev/null; then
    for prog in solve_c solve_cpp; do
        ANTIK_NO_TIMING=1 RAYON_NUM_THREADS=2 valgrind -q --error-exitcode=9 --leak-check=full \
            --errors-for-leak-kinds=definite,indirect,possible \
            --show-leak-kinds=definite,indirect,possible \
            --suppressions="$t/valgrind.supp" "$out/$prog" "$poses" 20
    done
    ANTIK_NO_TIMING=1 RAYON_NUM_THREADS=2 valgrind -q --error-exitcode=9 --leak-check=full \
        --errors-for-leak-kinds=definite,indirect,possible \
        --show-leak-kinds=definite,indirect,possible \
        --suppressions="$t/valgrind.supp" "$out/trees_c"
    echo "valgrind: no leaks, no invalid accesses"
else
    echo "valgrind not installed: the memory checks were skipped"
fi
