//! The shape of the library's source, as ARCHITECTURE.md states it: modules in layers that name
//! only the layers below them, no import loop between files, no source file over 600 lines, and
//! no error variant that holds only a `String`.
//!
//! A file "names" a module when it mentions a path `crate::a::b…` (use trees with braces
//! included: `use crate::{data::Data, model::Model}` names `data` and `model`), `super::b…` or a
//! name that a module re-exports (`crate::Friction` names the module that defines `Friction`,
//! as read from the `pub use` items of `lib.rs` and every `mod.rs`). Test modules (from
//! `#[cfg(test)]` on, and `tests.rs` files) and comments are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library's layers, bottom first, as drawn in ARCHITECTURE.md: a top-level module may name
/// only modules of a lower layer (and itself).
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["scalar"],
    &["spatial"],
    &["joint"],
    &["model"],
    &["data", "rng"],
    &["algorithms", "testing"],
    // a loader may compute derived constants with the algorithms (MJCF's `dampratio`)
    &["loaders", "lagrange"],
    &["builtin", "batch"],
    &["symbolic"],
    &["simulate"],
    &["identify", "linearize"],
    &["spec"],
];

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

/// Parses a path or use tree at the start of `s` (just after `crate` or `super`): every path it
/// spells, `::a::b`, `::a::{b, c::d}`, `::{a, b}` → `[a, b]`, `[a, c, d]`, ….
fn use_tree(s: &str) -> Vec<Vec<String>> {
    fn ident(s: &str) -> (&str, &str) {
        let s = s.trim_start();
        let len = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
        (&s[..len], &s[len..])
    }
    // a tree after the `::` that follows `prefix`
    fn tree<'a>(s: &'a str, prefix: &[String], out: &mut Vec<Vec<String>>) -> &'a str {
        let s = s.trim_start();
        if let Some(mut rest) = s.strip_prefix('{') {
            loop {
                rest = tree(rest, prefix, out).trim_start();
                if let Some(r) = rest.strip_prefix(',') {
                    rest = r;
                    if let Some(r) = rest.trim_start().strip_prefix('}') {
                        return r;
                    }
                } else if let Some(r) = rest.strip_prefix('}') {
                    return r;
                } else {
                    return rest;
                }
            }
        }
        let (name, rest) = ident(s);
        if name.is_empty() {
            if !prefix.is_empty() {
                out.push(prefix.to_vec());
            }
            return rest;
        }
        let mut path = prefix.to_vec();
        path.push(name.to_string());
        match rest.trim_start().strip_prefix("::") {
            Some(r) => tree(r, &path, out),
            None => {
                out.push(path);
                rest
            }
        }
    }
    let mut out = Vec::new();
    if let Some(r) = s.strip_prefix("::") {
        tree(r, &[], &mut out);
    }
    out
}

/// Every path after the word `word` (`crate` or `super`) in `text`.
fn paths_after(text: &str, word: &str) -> Vec<Vec<String>> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    while let Some(k) = text[start..].find(word) {
        let at = start + k;
        start = at + word.len();
        let before = at.checked_sub(1).map(|b| bytes[b]);
        if before.is_some_and(|b| b.is_ascii_alphanumeric() || b == b'_') {
            continue;
        }
        out.extend(use_tree(&text[start..]));
    }
    out
}

/// The library: every module (file) with its code, and the names each module re-exports
/// (`pub use path::{a, b}` → `a` and `b` of this module are defined at `path`).
struct Library {
    modules: BTreeMap<Vec<String>, PathBuf>,
    reexports: BTreeMap<(Vec<String>, String), Vec<String>>,
}

impl Library {
    fn read() -> Self {
        let mut files = Vec::new();
        sources(&src(), &mut files);
        files.retain(|p| p.file_name().unwrap() != "tests.rs");
        let modules: BTreeMap<Vec<String>, PathBuf> =
            files.iter().map(|p| (module_of(p), p.clone())).collect();
        let mut reexports = BTreeMap::new();
        for (m, p) in &modules {
            let text = code(p);
            let mut rest = &text[..];
            while let Some(k) = rest.find("pub use ") {
                let after = &rest[k + "pub use".len()..];
                rest = after;
                let (base, tree_text) = match after.trim_start().strip_prefix("crate") {
                    Some(t) => (Vec::new(), t.to_string()),
                    None => (m.clone(), format!("::{}", after.trim_start())),
                };
                for path in use_tree(&tree_text) {
                    if path.len() >= 2 {
                        let (name, module) = path.split_last().unwrap();
                        let full: Vec<String> = base.iter().cloned().chain(module.iter().cloned()).collect();
                        reexports.insert((m.clone(), name.clone()), full);
                    }
                }
            }
        }
        Self { modules, reexports }
    }

    /// The module a path from the crate root names: its longest prefix that is a module, or,
    /// where the next segment is a name that module re-exports, the module that name comes from.
    fn resolve(&self, parts: &[String]) -> Option<Vec<String>> {
        self.resolve_depth(parts, 0)
    }

    fn resolve_depth(&self, parts: &[String], depth: usize) -> Option<Vec<String>> {
        let k = (0..=parts.len()).rev().find(|k| self.modules.contains_key(&parts[..*k]))?;
        let module = parts[..k].to_vec();
        if let Some(name) = parts.get(k) {
            if let Some(source) = self.reexports.get(&(module.clone(), name.clone())) {
                if depth < 8 {
                    let mut full = source.clone();
                    full.push(name.clone());
                    full.extend(parts[k + 1..].iter().cloned());
                    return self.resolve_depth(&full, depth + 1).or(Some(module));
                }
            }
        }
        Some(module)
    }

    /// The modules each module's code names (itself left out).
    fn edges(&self) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
        let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
        for (m, p) in &self.modules {
            let text = code(p);
            let is_mod = matches!(p.file_name().unwrap().to_str(), Some("mod.rs" | "lib.rs"));
            // `super` of a.rs in folder f is f's module; of f/mod.rs it is f's parent
            let parent: Vec<String> =
                if is_mod { m[..m.len().saturating_sub(1)].to_vec() } else { m[..m.len() - 1].to_vec() };
            let mut targets = Vec::new();
            for path in paths_after(&text, "crate") {
                targets.extend(self.resolve(&path));
            }
            for path in paths_after(&text, "super") {
                let full: Vec<String> = parent.iter().cloned().chain(path).collect();
                targets.extend(self.resolve(&full));
            }
            let e = edges.entry(m.clone()).or_default();
            for t in targets {
                if &t != m && !t.is_empty() {
                    e.insert(t);
                }
            }
        }
        edges
    }
}

fn layer_of(top: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&top))
}

#[test]
fn every_module_names_only_the_layers_below_it() {
    let lib = Library::read();
    let mut unknown = BTreeSet::new();
    let mut breaches = Vec::new();
    for (m, targets) in lib.edges() {
        let Some(top) = m.first() else { continue };
        let Some(own) = layer_of(top) else {
            unknown.insert(top.clone());
            continue;
        };
        for t in targets {
            let other = &t[0];
            if other == top {
                continue;
            }
            match layer_of(other) {
                Some(l) if l < own => {}
                Some(l) => breaches.push(format!(
                    "{} (layer {own}) names {} (layer {l})",
                    m.join("::"),
                    t.join("::")
                )),
                None => {
                    unknown.insert(other.clone());
                }
            }
        }
    }
    assert!(
        unknown.is_empty() && breaches.is_empty(),
        "modules missing from LAYERS: {unknown:?}\nmodules naming a layer not below their own:\n{}",
        breaches.join("\n")
    );
}

#[test]
fn the_path_reader_sees_use_trees_and_reexports() {
    let t = use_tree("::{data::Data, model::{Model, Joint}, scalar}::x");
    assert_eq!(
        t,
        vec![
            vec!["data".to_string(), "Data".into()],
            vec!["model".into(), "Model".into()],
            vec!["model".into(), "Joint".into()],
            vec!["scalar".into()],
        ]
    );
    let lib = Library::read();
    // `crate::Model` is re-exported at the root from `model`
    assert_eq!(lib.resolve(&["Model".to_string()]), Some(vec!["model".to_string()]));
}

#[test]
fn no_import_loops_between_library_files() {
    let lib = Library::read();
    let edges = lib.edges();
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
