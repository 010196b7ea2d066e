//! The documentation, run as a newcomer would run it: every `console` block of README.md,
//! ARCHITECTURE.md, docs/*.md and examples/README.md is executed and its output compared, and
//! every TOML and URDF model snippet is loaded. (Rust snippets of README.md and docs/*.md are
//! doc tests of the library: see `crates/armdyn/src/lib.rs`.)
//!
//! A `console` block holds commands after `$ ` and, below each, what it prints (standard output
//! and standard error together). In the expected text `[..]` matches anything within a line and
//! a line `...` matches any number of lines. A command whose expected output has no line
//! starting with `error:` must exit with status 0; one that shows an error must not.
//!
//! Each file's commands run in one fresh temporary folder that holds links to the repository's
//! `examples/`, `models/`, `crates/` and `docs/`, so paths read as from the repository root and
//! the files the commands write land in the temporary folder. `armdyn` on the PATH is the binary
//! under test.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// The documentation files: README.md, ARCHITECTURE.md, docs/*.md, examples/README.md.
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut files =
        vec![root.join("README.md"), root.join("ARCHITECTURE.md"), root.join("examples/README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// A fenced code block: its info string, first line number and text.
struct Block {
    info: String,
    line: usize,
    text: String,
}

fn blocks(markdown: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut current: Option<Block> = None;
    for (k, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(info) = trimmed.strip_prefix("```") {
            match current.take() {
                Some(b) => out.push(b),
                None => {
                    current = Some(Block { info: info.trim().to_string(), line: k + 2, text: String::new() })
                }
            }
        } else if let Some(b) = current.as_mut() {
            b.text.push_str(line);
            b.text.push('\n');
        }
    }
    assert!(current.is_none(), "unclosed code block");
    out
}

/// Whether `actual` matches `pattern`, where `[..]` matches any text.
fn line_matches(pattern: &str, actual: &str) -> bool {
    let parts: Vec<&str> = pattern.split("[..]").collect();
    if parts.len() == 1 {
        return pattern == actual;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !actual.starts_with(first) || actual.len() < first.len() + last.len() || !actual.ends_with(last) {
        return false;
    }
    let mut rest = &actual[first.len()..actual.len() - last.len()];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    true
}

/// Whether the lines of `actual` match the expected lines (with `...` for any lines).
fn output_matches(expected: &[&str], actual: &[&str]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((&"...", rest)) => (0..=actual.len()).any(|skip| output_matches(rest, &actual[skip..])),
        Some((first, rest)) => {
            !actual.is_empty() && line_matches(first, actual[0]) && output_matches(rest, &actual[1..])
        }
    }
}

/// A fresh folder with links to the repository's example inputs, models, crates and docs, and
/// a `bin/armdyn` link to the binary under test.
fn sandbox(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("armdyn-docs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("bin")).unwrap();
    for entry in ["examples", "models", "crates", "docs"] {
        std::os::unix::fs::symlink(root().join(entry), dir.join(entry)).unwrap();
    }
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_armdyn"), dir.join("bin/armdyn")).unwrap();
    let bin = dir.join("bin");
    (dir, bin)
}

/// Runs every `console` block of `file`; returns the failures.
fn run_console_blocks(file: &Path) -> (usize, Vec<String>) {
    let text = std::fs::read_to_string(file).unwrap();
    let name = file.strip_prefix(root()).unwrap().display().to_string();
    let (dir, bin) = sandbox(&name.replace('/', "_"));
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let (mut commands, mut failures) = (0, Vec::new());
    for block in blocks(&text).iter().filter(|b| b.info == "console") {
        let lines: Vec<&str> = block.text.lines().collect();
        let mut k = 0;
        while k < lines.len() {
            let Some(command) = lines[k].strip_prefix("$ ") else {
                failures.push(format!("{name}:{}: a console block line outside a command", block.line + k));
                k += 1;
                continue;
            };
            let at = block.line + k;
            k += 1;
            let start = k;
            while k < lines.len() && !lines[k].starts_with("$ ") {
                k += 1;
            }
            let expected: Vec<&str> = lines[start..k].iter().map(|l| l.trim_end()).collect();
            let out = Command::new("sh")
                .arg("-c")
                .arg(format!("{command} 2>&1"))
                .current_dir(&dir)
                .env("PATH", &path)
                .output()
                .unwrap();
            commands += 1;
            let stdout = String::from_utf8_lossy(&out.stdout);
            let actual: Vec<&str> = stdout.lines().map(str::trim_end).collect();
            let shows_error = expected.iter().any(|l| l.starts_with("error:"));
            if !output_matches(&expected, &actual) {
                failures.push(format!(
                    "{name}:{at}: `{command}` printed\n{}\n--- but the docs show ---\n{}",
                    actual.join("\n"),
                    expected.join("\n")
                ));
            } else if out.status.success() == shows_error {
                failures.push(format!("{name}:{at}: `{command}` exited with {}", out.status));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    (commands, failures)
}

#[test]
fn every_console_example_of_the_docs_prints_what_the_docs_show() {
    let (mut commands, mut failures) = (0, Vec::new());
    for file in documents() {
        let (n, f) = run_console_blocks(&file);
        commands += n;
        failures.extend(f);
    }
    assert!(
        failures.is_empty(),
        "{} of {commands} documented commands differ:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    assert!(commands >= 30, "only {commands} documented commands found");
}

/// `armdyn` commands belong in `console` blocks (run and checked above); `sh` blocks hold only
/// commands of other tools (cargo, pip, the scripts), which CI or the benchmarks run.
#[test]
fn armdyn_commands_are_only_shown_in_checked_console_blocks() {
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for block in blocks(&text).iter().filter(|b| b.info == "sh" || b.info == "bash" || b.info.is_empty())
        {
            for (k, line) in block.text.lines().enumerate() {
                let command = line.trim_start().trim_start_matches("$ ");
                assert!(
                    !command.starts_with("armdyn ") && command != "armdyn",
                    "{}:{}: `{line}` is an armdyn command in an unchecked block: make the block `console`",
                    file.display(),
                    block.line + k
                );
            }
        }
    }
}

/// Every TOML model snippet (with `[[joint]]` or a `[dh]` table) and every URDF and MJCF snippet
/// of the docs loads.
#[test]
fn every_model_snippet_of_the_docs_loads() {
    let dir = std::env::temp_dir().join(format!("armdyn-docs-models-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut loaded = 0;
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for block in blocks(&text) {
            let path = match block.info.as_str() {
                "toml" if block.text.contains("[[joint]]") || block.text.contains("[dh]") => {
                    dir.join("snippet.toml")
                }
                "xml" if block.text.contains("<robot") => dir.join("snippet.urdf"),
                "xml" if block.text.contains("<mujoco") => dir.join("snippet.xml"),
                _ => continue,
            };
            std::fs::write(&path, &block.text).unwrap();
            if let Err(e) = armdyn::load_model(path.to_str().unwrap()) {
                panic!("{}:{}: the snippet does not load: {e}", file.display(), block.line);
            }
            loaded += 1;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(loaded >= 3, "only {loaded} model snippets found");
}

#[test]
fn the_matcher_understands_wildcards() {
    assert!(line_matches("took [..] s", "took 0.09 s"));
    assert!(line_matches("[..]", "anything"));
    assert!(!line_matches("took [..] s", "took 0.09 ms!"));
    assert!(line_matches("a[..]b[..]c", "a1b2c"));
    assert!(!line_matches("a[..]b[..]c", "a1c2b"));
    assert!(output_matches(&["x", "...", "z"], &["x", "y1", "y2", "z"]));
    assert!(output_matches(&["x", "...", "z"], &["x", "z"]));
    assert!(!output_matches(&["x", "z"], &["x", "y", "z"]));
}

/// The README is a front door: at most 250 lines, and it opens with the two commands a newcomer
/// needs (the main job on a built-in model, the tests), each runnable on a fresh clone.
#[test]
fn the_readme_is_a_short_front_door_that_opens_with_the_two_commands() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = text.lines().count();
    assert!(lines <= 250, "README.md has {lines} lines; measurement tables and details belong in docs/");
    let first = blocks(&text).into_iter().find(|b| b.info == "sh").expect("README.md has no sh block");
    let commands: Vec<&str> = first.text.lines().map(|l| l.split('#').next().unwrap().trim()).collect();
    assert_eq!(commands, ["cargo run --release -- simulate", "cargo test --workspace --release"]);
    let two = text.find("## The two commands").expect("README.md has no 'The two commands' section");
    assert!(two < text.find("## Install").unwrap(), "the two commands come before everything else");
}

/// Every page with Rust snippets is compiled as a doc test (`crates/armdyn/src/lib.rs` includes
/// it), so a snippet cannot rot unseen.
#[test]
fn every_page_with_rust_snippets_is_a_doc_test() {
    let lib = std::fs::read_to_string(root().join("crates/armdyn/src/lib.rs")).unwrap();
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        if blocks(&text).iter().any(|b| b.info == "rust") {
            let relative = file.strip_prefix(root()).unwrap().to_string_lossy().replace('\\', "/");
            assert!(
                lib.contains(&format!("include_str!(\"../../../{relative}\")")),
                "{relative} has Rust snippets but crates/armdyn/src/lib.rs does not include it as a doc test"
            );
        }
    }
}
