//! The shape of the library's source, as ARCHITECTURE.md states it: no import loop between its
//! files, no source file over 600 lines, and no error variant that holds only a `String`.
//!
//! A file "names" another when it mentions `crate::a::b` or `super::b` (resolved to the longest
//! module path that is a file); test modules (from `#[cfg(test)]` on, and `tests.rs` files) are
//! left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `a/b/mod.rs` → `a::b`, `a/c.rs` → `a::c`, `lib.rs` → the crate root (empty).
fn module_of(path: &Path) -> Vec<String> {
    let rel = path.strip_prefix(src()).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The text before the first `#[cfg(test)]`, without `//` comments.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = match text.find("#[cfg(test)]") {
        Some(k) => &text[..k],
        None => &text[..],
    };
    text.lines().map(|l| l.find("//").map_or(l, |k| &l[..k])).collect::<Vec<_>>().join("\n")
}

/// Every `PREFIX::a::b::...` path in `text` (identifiers after the prefix).
fn paths_after(text: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut start = 0;
    while let Some(k) = text[start..].find(prefix) {
        let at = start + k;
        start = at + prefix.len();
        if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
            continue;
        }
        let mut parts = Vec::new();
        let mut rest = &text[start..];
        while let Some(r) = rest.strip_prefix("::") {
            let len = r.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(r.len());
            if len == 0 {
                break;
            }
            parts.push(r[..len].to_string());
            rest = &r[len..];
        }
        if !parts.is_empty() {
            out.push(parts);
        }
    }
    out
}

#[test]
fn no_import_loops_between_library_files() {
    let mut files = Vec::new();
    sources(&src(), &mut files);
    files.retain(|p| p.file_name().unwrap() != "tests.rs");
    let modules: BTreeMap<Vec<String>, PathBuf> = files.iter().map(|p| (module_of(p), p.clone())).collect();
    let resolve = |parts: &[String]| -> Option<Vec<String>> {
        (1..=parts.len()).rev().map(|k| parts[..k].to_vec()).find(|m| modules.contains_key(m))
    };
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, p) in &modules {
        let text = code(p);
        let is_mod = matches!(p.file_name().unwrap().to_str(), Some("mod.rs" | "lib.rs"));
        // `super` of a.rs in folder f is f's module; of f/mod.rs it is f's parent
        let parent: Vec<String> =
            if is_mod { m[..m.len().saturating_sub(1)].to_vec() } else { m[..m.len() - 1].to_vec() };
        let mut targets = Vec::new();
        for path in paths_after(&text, "crate") {
            targets.extend(resolve(&path));
        }
        for path in paths_after(&text, "super") {
            let full: Vec<String> = parent.iter().cloned().chain(path).collect();
            targets.extend(resolve(&full));
        }
        let e = edges.entry(m.clone()).or_default();
        for t in targets {
            if &t != m && !t.is_empty() {
                e.insert(t);
            }
        }
    }
    // a loop: a module reachable from one of its own targets
    let mut loops = Vec::new();
    for (m, targets) in &edges {
        for t in targets {
            let mut seen = BTreeSet::new();
            let mut stack = vec![t.clone()];
            while let Some(x) = stack.pop() {
                if &x == m {
                    loops.push(format!("{} -> {} -> ... -> {}", m.join("::"), t.join("::"), m.join("::")));
                    break;
                }
                if seen.insert(x.clone()) {
                    stack.extend(edges.get(&x).into_iter().flatten().cloned());
                }
            }
        }
    }
    assert!(loops.is_empty(), "import loops:\n{}", loops.join("\n"));
}

#[test]
fn no_library_source_file_is_over_600_lines() {
    let mut files = Vec::new();
    sources(&src(), &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).unwrap().lines().count();
            (n > 600).then(|| format!("{} ({n} lines)", p.display()))
        })
        .collect();
    assert!(long.is_empty(), "files over 600 lines: {long:?}");
}

#[test]
fn no_error_variant_holds_only_a_string() {
    let mut files = Vec::new();
    sources(&src(), &mut files);
    let mut found = Vec::new();
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        // the enums that derive thiserror's Error
        let mut rest = &text[..];
        while let Some(k) = rest.find("#[derive(") {
            let after = &rest[k..];
            let end = after.find('\n').unwrap_or(after.len());
            let is_error = after[..end].contains("Error");
            rest = &after[end..];
            if !is_error {
                continue;
            }
            let Some(e) = rest.find("enum ") else { continue };
            let Some(open) = rest[e..].find('{') else { continue };
            let body_start = e + open + 1;
            let mut depth = 1;
            let mut close = body_start;
            for (i, c) in rest[body_start..].char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if depth == 0 {
                    close = body_start + i;
                    break;
                }
            }
            for line in rest[body_start..close].lines() {
                let l = line.trim();
                if l.ends_with("(String),") || l.ends_with("(String)") {
                    found.push(format!("{}: {l}", p.display()));
                }
            }
            rest = &rest[close..];
        }
    }
    assert!(found.is_empty(), "error variants holding only a String: {found:?}");
}
