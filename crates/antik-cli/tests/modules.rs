//! The module graph of every crate has no circles: read from its sources (every
//! `crate::…` and `super::…` path of every file), it is checked at two levels, the
//! crate's top-level modules and its files: antik-core, antik, the command line's
//! library (`src/`) and its binary (`src/bin/antik/`). An edge between a module and its own
//! submodules (re-exports, a child using its parent's items) is structure, not a
//! dependency, and is left out. `cargo test modules -- --nocapture` prints the
//! top-level graph.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's module path: `src/solve/stages/polish.rs` is `solve::stages::polish`,
/// `src/solve/mod.rs` is `solve`, `src/lib.rs` the root (empty).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts
        .last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        parts.pop();
    }
    parts
}

/// The module paths a file's code names: `crate::a::b…` and `super::…` (resolved
/// against the file's module), including the heads of `use crate::a::{b, c}`.
fn references(text: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let code: String = text
        .lines()
        .filter(|l| {
            let t = l.trim_start();
            !(t.starts_with("//") || t.starts_with("#!["))
        })
        .collect::<Vec<_>>()
        .join("\n");
    let bytes = code.as_bytes();
    for (start, prefix) in [("crate::", 0usize), ("super::", 1)] {
        let mut from = 0;
        while let Some(i) = code[from..].find(start) {
            let at = from + i;
            from = at + start.len();
            // Not part of a longer identifier (`$crate::`, `my_super::`).
            if at > 0
                && (bytes[at - 1].is_ascii_alphanumeric()
                    || bytes[at - 1] == b'_'
                    || bytes[at - 1] == b'$')
            {
                continue;
            }
            // `super` is the module's parent (for `a/b.rs` and `a/mod.rs` alike).
            let mut path: Vec<String> = if prefix == 0 {
                Vec::new()
            } else {
                module[..module.len().saturating_sub(1)].to_vec()
            };
            let mut rest = &code[at + start.len()..];
            loop {
                let end = rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                if end == 0 {
                    break;
                }
                let seg = &rest[..end];
                if seg == "super" {
                    path.pop();
                } else {
                    path.push(seg.to_string());
                }
                rest = &rest[end..];
                if let Some(r) = rest.strip_prefix("::") {
                    rest = r;
                    if rest.starts_with('{') {
                        break;
                    }
                } else {
                    break;
                }
            }
            out.push(path);
        }
    }
    out
}

/// The longest module of `known` that `path` starts with.
fn resolve<'a>(path: &[String], known: &'a BTreeSet<Vec<String>>) -> Option<&'a Vec<String>> {
    (1..=path.len())
        .rev()
        .find_map(|k| known.get(&path[..k].to_vec()))
}

/// A cycle of `graph`, if it has one.
fn cycle<N: Ord + Clone>(graph: &BTreeMap<N, BTreeSet<N>>) -> Option<Vec<N>> {
    fn visit<N: Ord + Clone>(
        n: &N,
        graph: &BTreeMap<N, BTreeSet<N>>,
        state: &mut BTreeMap<N, u8>,
        stack: &mut Vec<N>,
    ) -> Option<Vec<N>> {
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for m in graph.get(n).into_iter().flatten() {
            match state.get(m).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|x| x == m).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n).copied().unwrap_or(0) == 0
            && let Some(c) = visit(n, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

fn is_within(a: &[String], b: &[String]) -> bool {
    a.len() >= b.len() && a[..b.len()] == *b
}

/// Checks the crate whose sources are under `src` (leaving out `skip`); returns
/// its edges between files.
fn no_circles(src: &Path, skip: Option<&Path>) -> usize {
    let mut all = Vec::new();
    files(src, &mut all);
    if let Some(skip) = skip {
        all.retain(|f| !f.starts_with(skip));
    }
    let modules: BTreeMap<Vec<String>, PathBuf> =
        all.iter().map(|f| (module_of(src, f), f.clone())).collect();
    let known: BTreeSet<Vec<String>> = modules.keys().cloned().collect();
    let mut files_graph: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    let mut top: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, file) in &modules {
        if m.is_empty() {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        let edges = files_graph.entry(m.clone()).or_default();
        top.entry(m[0].clone()).or_default();
        for r in references(&text, m) {
            let Some(to) = resolve(&r, &known) else {
                continue;
            };
            if to.is_empty() || is_within(m, to) || is_within(to, m) {
                continue;
            }
            edges.insert(to.clone());
            if to[0] != m[0] {
                top.entry(m[0].clone()).or_default().insert(to[0].clone());
            }
        }
    }
    println!("{}:", src.display());
    for (m, to) in &top {
        println!(
            "  {m} -> {}",
            to.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    if let Some(c) = cycle(&top) {
        panic!(
            "{}: a circle between top-level modules: {}",
            src.display(),
            c.join(" -> ")
        );
    }
    if let Some(c) = cycle(&files_graph) {
        let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
        panic!(
            "{}: a circle between modules: {}",
            src.display(),
            names.join(" -> ")
        );
    }
    files_graph.values().map(BTreeSet::len).sum()
}

#[test]
fn the_module_graph_has_no_circles() {
    let root = crate::support::root();
    let core = no_circles(&root.join("crates/antik-core/src"), None);
    let facade = no_circles(&root.join("crates/antik/src"), None);
    let src = root.join("crates/antik-cli/src");
    let cli = no_circles(&src, Some(&src.join("bin")));
    let bin = no_circles(&src.join("bin/antik"), None);
    assert!(
        core > 50 && facade > 5 && cli + bin > 5,
        "the parser must see the crates' edges: {core}, {facade}, {cli}, {bin}"
    );
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let mut g: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    g.entry("a").or_default().insert("b");
    g.entry("b").or_default().insert("c");
    g.entry("c").or_default().insert("a");
    assert_eq!(cycle(&g), Some(vec!["a", "b", "c", "a"]));
    g.get_mut("c").unwrap().clear();
    assert_eq!(cycle(&g), None);
}

/// The length in lines of every function of `text` (from its `fn` line to the line
/// closing its body), with the line it starts on and its name: braces counted
/// outside strings, characters and comments.
fn function_lengths(text: &str) -> Vec<(usize, usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let code_of = |l: &str| -> String {
        // Strings, character literals and line comments hold no braces that count.
        let mut out = String::new();
        let (mut in_str, mut chars) = (false, l.chars().peekable());
        while let Some(c) = chars.next() {
            match c {
                '\\' if in_str => {
                    chars.next();
                }
                '"' => in_str = !in_str,
                '/' if !in_str && chars.peek() == Some(&'/') => break,
                '\'' if !in_str => {
                    // A character literal ('{', '\\'') or a lifetime ('a).
                    let rest: String = chars.clone().take(3).collect();
                    if rest.starts_with('\\') {
                        chars.nth(2);
                    } else if rest.chars().nth(1) == Some('\'') {
                        chars.nth(1);
                    }
                }
                c if !in_str => out.push(c),
                _ => {}
            }
        }
        out
    };
    let mut found = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let head = t
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("pub ")
            .trim_start_matches("const ")
            .trim_start_matches("unsafe ")
            .trim_start_matches("extern \"C\" ");
        let Some(rest) = head.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let (mut depth, mut opened) = (0i64, false);
        for (j, l) in lines.iter().enumerate().skip(i) {
            let code = code_of(l);
            for c in code.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if (opened && depth == 0) || (!opened && code.trim_end().ends_with(';')) {
                found.push((j - i + 1, i + 1, name.clone()));
                break;
            }
        }
    }
    found
}

#[test]
fn no_function_is_longer_than_100_lines() {
    let root = crate::support::root();
    let mut all = Vec::new();
    for dir in ["crates", "python/src", "fuzz/fuzz_targets"] {
        files(&root.join(dir), &mut all);
    }
    all.retain(|f| !f.components().any(|c| c.as_os_str() == "target"));
    let mut long = Vec::new();
    for f in &all {
        for (n, line, name) in function_lengths(&std::fs::read_to_string(f).unwrap()) {
            if n > 100 {
                long.push(format!("{}:{line} {name} ({n} lines)", f.display()));
            }
        }
    }
    assert!(
        all.len() > 100,
        "the scan must see the sources: {} files",
        all.len()
    );
    assert!(long.is_empty(), "functions over 100 lines: {long:#?}");
    // The counter itself: a 3-line function, braces in strings and characters not
    // counted.
    let text = "fn f() {\n    let s = \"{{\"; let c = '{';\n}\nfn g();\n";
    assert_eq!(
        function_lengths(text),
        vec![(3, 1, "f".into()), (1, 4, "g".into())]
    );
}
