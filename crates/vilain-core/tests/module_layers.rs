//! The crate's top-level modules import one another one way only: no module reaches itself
//! through `crate::` paths. A cycle makes two layers one (the offline estimators could no longer
//! be read, tested or reused without the LLM side, or the knowledge file's schema without the
//! estimators), so it fails here rather than in review.
//!
//! The graph is read from the source text: comments, string literals and `#[cfg(test)]` items are
//! left out (a test may reach anywhere); `crate::m`, `crate::{m, ..}`, the crate root's
//! re-exports (`crate::Knowledge` is `knowledge`) and a top-level file's `super::m` are edges.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One edge `from -> to`, with the first line that makes it.
type Graph = BTreeMap<String, BTreeMap<String, String>>;

/// The code of a file with comments, string and char literals blanked out (lines kept), so that
/// neither `// crate::x` nor `"crate::x"` counts and braces can be matched.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if c[i] == 'r' && (next == Some('"') || next == Some('#')) && !ident_char(c.get(i.wrapping_sub(1))) {
            // r"..." or r#"..."#
            let mut j = i + 1;
            while c.get(j) == Some(&'#') {
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            let hashes = j - i - 1;
            let mut k = j + 1;
            while k < c.len() && !(c[k] == '"' && (0..hashes).all(|h| c.get(k + 1 + h) == Some(&'#'))) {
                k += 1;
            }
            let end = (k + 1 + hashes).min(c.len());
            for &ch in &c[i..end] {
                blank(&mut out, ch);
            }
            i = end;
        } else if c[i] == '"' {
            blank(&mut out, c[i]);
            i += 1;
            while i < c.len() && c[i] != '"' {
                let step = if c[i] == '\\' { 2 } else { 1 };
                for &ch in &c[i..(i + step).min(c.len())] {
                    blank(&mut out, ch);
                }
                i += step;
            }
            if i < c.len() {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '\'' {
            // '\n', '\'', 'x' are chars; 'a without a closing quote is a lifetime.
            let len = if next == Some('\\') {
                (i + 2..c.len()).find(|&k| c[k] == '\'').map(|k| k + 1 - i)
            } else if c.get(i + 2) == Some(&'\'') {
                Some(3)
            } else {
                None
            };
            match len {
                Some(n) => {
                    for &ch in &c[i..(i + n).min(c.len())] {
                        blank(&mut out, ch);
                    }
                    i += n;
                }
                None => {
                    out.push(c[i]);
                    i += 1;
                }
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn ident_char(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// The code without the items that `#[cfg(test)]` marks: to the item's `;`, or its `{ ... }`.
fn without_test_items(code: &str) -> String {
    const MARK: &str = "#[cfg(test)]";
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find(MARK) {
        out.push_str(&rest[..at]);
        let item = &rest[at + MARK.len()..];
        let mut depth = 0usize;
        let mut end = item.len();
        for (k, ch) in item.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        end = k + 1;
                        break;
                    }
                }
                ';' if depth == 0 => {
                    end = k + 1;
                    break;
                }
                _ => {}
            }
        }
        out.extend(item[..end].chars().filter(|&c| c == '\n'));
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

fn ident_at(s: &str) -> &str {
    let s = s.trim_start();
    let end = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    &s[..end]
}

/// The first segment of each path in `{a::b, c, d::{e, f}}` (`s` starts after the `{`).
fn group_heads(s: &str) -> Vec<&str> {
    let mut heads = Vec::new();
    let (mut depth, mut start) = (0usize, 0usize);
    for (k, ch) in s.char_indices() {
        match ch {
            '{' => depth += 1,
            '}' if depth == 0 => {
                heads.push(ident_at(&s[start..k]));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                heads.push(ident_at(&s[start..k]));
                start = k + 1;
            }
            _ => {}
        }
    }
    heads.into_iter().filter(|h| !h.is_empty()).collect()
}

/// The names the crate root re-exports (`pub use knowledge::Knowledge;`), by the module they
/// come from.
fn reexports(lib: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for stmt in lib.split(';') {
        let Some(path) = stmt.trim().strip_prefix("pub use ") else { continue };
        let path = path.trim().trim_start_matches("crate::").trim_start_matches("self::");
        let module = ident_at(path);
        let tail = path[module.len()..].trim_start_matches("::");
        let names: Vec<&str> = match tail.strip_prefix('{') {
            Some(group) => group.trim_end_matches('}').split(',').collect(),
            None => vec![tail],
        };
        for n in names {
            // `a::B`, `B as C`: the name the root exports.
            let n = n.split(" as ").last().unwrap_or(n);
            let n = n.rsplit("::").next().unwrap_or(n).trim();
            if !n.is_empty() {
                out.insert(n.to_string(), module.to_string());
            }
        }
    }
    out
}

/// The top-level module graph of a crate's files, given as (path under src/, text).
fn graph(files: &[(String, String)]) -> Graph {
    let top = |path: &str| path.split('/').next().unwrap_or(path).trim_end_matches(".rs").to_string();
    let modules: BTreeSet<String> = files.iter().map(|(p, _)| top(p)).filter(|m| m != "lib" && m != "main").collect();
    let lib = files.iter().find(|(p, _)| p == "lib.rs").map(|(_, t)| code_only(t)).unwrap_or_default();
    let root_names = reexports(&lib);
    let mut g = Graph::new();
    for (path, text) in files {
        let from = top(path);
        if from == "lib" {
            continue;
        }
        // How many `super::` lead from this file to the crate root: `a.rs`, `a/mod.rs` 1; `a/b.rs` 2.
        let depth = path.split('/').count() - usize::from(path.ends_with("/mod.rs"));
        let code = without_test_items(&code_only(text));
        let lines: Vec<&str> = text.lines().collect();
        for (n, line) in code.lines().enumerate() {
            let mut targets = Vec::new();
            for (at, _) in line.match_indices("crate::") {
                if ident_char(line[..at].chars().last().as_ref()) {
                    continue; // `vilain_core::` or another crate's path
                }
                let rest = &line[at + "crate::".len()..];
                match rest.strip_prefix('{') {
                    Some(group) => targets.extend(group_heads(group)),
                    None => targets.push(ident_at(rest)),
                }
            }
            // `super::super::m` from `a/b.rs` is `crate::m`: a run of `super::` as long as the depth.
            for (at, _) in line.match_indices("super::") {
                let before = line[..at].chars().last();
                if ident_char(before.as_ref()) || before == Some(':') {
                    continue; // inside a run, or `self::super`
                }
                let mut rest = &line[at..];
                let mut run = 0;
                while let Some(r) = rest.strip_prefix("super::") {
                    rest = r;
                    run += 1;
                }
                if run == depth {
                    match rest.strip_prefix('{') {
                        Some(group) => targets.extend(group_heads(group)),
                        None => targets.push(ident_at(rest)),
                    }
                }
            }
            for t in targets {
                let to = root_names.get(t).cloned().unwrap_or_else(|| t.to_string());
                if to != from && modules.contains(&to) {
                    let why = format!("{path}:{}: {}", n + 1, lines.get(n).map_or("", |l| l.trim()));
                    g.entry(from.clone()).or_default().entry(to).or_insert(why);
                }
            }
        }
    }
    g
}

/// A cycle `a -> b -> ... -> a`, if the graph has one.
fn find_cycle(g: &Graph) -> Option<Vec<String>> {
    fn visit(
        g: &Graph,
        m: &str,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        on_stack: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        stack.push(m.to_string());
        on_stack.insert(m.to_string());
        for next in g.get(m).into_iter().flat_map(|e| e.keys()) {
            if on_stack.contains(next) {
                let from = stack.iter().position(|s| s == next).expect("on the stack");
                let mut cycle = stack[from..].to_vec();
                cycle.push(next.clone());
                return Some(cycle);
            }
            if !done.contains(next) {
                if let Some(c) = visit(g, next, stack, done, on_stack) {
                    return Some(c);
                }
            }
        }
        stack.pop();
        on_stack.remove(m);
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        if !done.contains(m) {
            if let Some(c) = visit(g, m, &mut Vec::new(), &mut done, &mut BTreeSet::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn reaches(g: &Graph, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut todo = vec![from.to_string()];
    while let Some(m) = todo.pop() {
        for next in g.get(&m).into_iter().flat_map(|e| e.keys()) {
            if next == to {
                return true;
            }
            if seen.insert(next.clone()) {
                todo.push(next.clone());
            }
        }
    }
    false
}

fn read_src(dir: &Path, under: &str, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).expect("src/ reads").map(|e| e.expect("entry").path()).collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().expect("a name").to_string_lossy().to_string();
        let rel = if under.is_empty() { name } else { format!("{under}/{name}") };
        if p.is_dir() {
            read_src(&p, &rel, out);
        } else if rel.ends_with(".rs") {
            out.push((rel, std::fs::read_to_string(&p).expect("a source file reads")));
        }
    }
}

fn crate_graph() -> Graph {
    let mut files = Vec::new();
    read_src(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), "", &mut files);
    graph(&files)
}

fn render(g: &Graph) -> String {
    g.iter().map(|(m, to)| format!("  {m} -> {}\n", to.keys().cloned().collect::<Vec<_>>().join(", "))).collect()
}

#[test]
fn no_module_imports_another_in_a_circle() {
    let g = crate_graph();
    // The reader sees the graph at all: the interpreter orchestrates the estimators.
    assert!(reaches(&g, "interpreter", "estimate"), "the import graph was not read:\n{}", render(&g));
    if let Some(cycle) = find_cycle(&g) {
        let why: String = cycle.windows(2).map(|w| format!("  {} -> {}: {}\n", w[0], w[1], g[&w[0]][&w[1]])).collect();
        panic!("modules import one another in a circle: {}\n{why}the whole graph:\n{}", cycle.join(" -> "), render(&g));
    }
}

#[test]
fn the_estimators_the_knowledge_schema_and_the_cross_check_stay_below_the_llm_side() {
    let g = crate_graph();
    // Estimators return values and the interpreter records them; the LLM estimators are `ask`.
    for above in ["ask", "interpreter", "refine", "trace", "prompt", "llm", "examples"] {
        assert!(!reaches(&g, "estimate", above), "estimate reaches {above}:\n{}", render(&g));
    }
    for above in ["estimate", "ask", "interpreter", "trace", "llm"] {
        assert!(!reaches(&g, "knowledge", above), "knowledge reaches {above}:\n{}", render(&g));
    }
    assert!(!reaches(&g, "cross_check", "interpreter"), "cross_check reaches interpreter:\n{}", render(&g));
}

#[test]
fn the_reader_finds_a_circle_and_ignores_comments_strings_and_tests() {
    let files = |a: &str| {
        vec![
            ("lib.rs".to_string(), "pub mod a;\npub mod b;\npub mod c;\npub use b::Thing;\n".to_string()),
            ("a.rs".to_string(), a.to_string()),
            ("b/mod.rs".to_string(), "use crate::{c::X, std_like};\n".to_string()),
            ("b/inner.rs".to_string(), "fn f() { let _ = super::super::a::f; }\n".to_string()),
            ("c.rs".to_string(), "// use crate::a;\nconst S: &str = \"crate::a\";\n".to_string()),
        ]
    };
    let g = graph(&files("fn f() {}\n#[cfg(test)]\nmod tests { use crate::b; }\nfn g() {}\n"));
    assert_eq!(find_cycle(&g), None, "{}", render(&g));
    assert!(reaches(&g, "b", "c") && reaches(&g, "b", "a") && !reaches(&g, "c", "a"), "{}", render(&g));
    // Through the root's re-export: `crate::Thing` is `b`, and b reaches a.
    let g = graph(&files("fn f(_: crate::Thing) {}\n"));
    assert_eq!(find_cycle(&g), Some(vec!["a".into(), "b".into(), "a".into()]), "{}", render(&g));
    let g = graph(&files("use super::c;\n"));
    assert!(reaches(&g, "a", "c"), "{}", render(&g));
}
