#!/usr/bin/env python3
"""Lists the functions of the Rust sources under the given folders (default: the
workspace's crates, the command line's with its tests and benches among them, the
Python binding and the fuzz targets) longer than a bound (default 100 lines), longest first; exits 1
when there is one. Data tables (a `const` or `static`) are not functions. The test
`modules::no_function_is_longer_than_100_lines` checks the same.
Usage: scripts/long_functions.py [--max N] [--all] [DIR...]"""
import re, sys, pathlib

FN = re.compile(r'^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:unsafe\s+)?(?:extern\s+"[^"]*"\s+)?fn\s+(\w+)')

def functions(path):
    lines = path.read_text().split('\n')
    i = 0
    while i < len(lines):
        m = FN.match(lines[i])
        if not m:
            i += 1
            continue
        # The body: from the first `{` after the signature to its matching `}`.
        depth, start, j, opened = 0, i, i, False
        while j < len(lines):
            code = re.sub(r'"(?:\\.|[^"\\])*"|//.*', '', lines[j])
            code = re.sub(r"'(?:\\.|[^'\\])'", '', code)
            for c in code:
                if c == '{':
                    depth += 1
                    opened = True
                elif c == '}':
                    depth -= 1
            if opened and depth == 0:
                break
            if not opened and code.rstrip().endswith(';'):
                break
            j += 1
        yield m.group(1), start + 1, j - start + 1
        i = start + 1

def main():
    args = sys.argv[1:]
    bound = 100
    if '--max' in args:
        k = args.index('--max')
        bound = int(args[k + 1])
        del args[k:k + 2]
    show_all = '--all' in args
    args = [a for a in args if a != '--all']
    roots = [pathlib.Path(a) for a in (args or ['crates', 'python/src', 'fuzz/fuzz_targets'])]
    found = []
    for root in roots:
        for p in sorted(root.rglob('*.rs')):
            for name, line, n in functions(p):
                if n > bound or show_all:
                    found.append((n, f'{p}:{line}', name))
    for n, where, name in sorted(found, reverse=True):
        print(f'{n:5}  {where}  {name}')
    return 1 if any(n > bound for n, _, _ in found) else 0

if __name__ == '__main__':
    sys.exit(main())
