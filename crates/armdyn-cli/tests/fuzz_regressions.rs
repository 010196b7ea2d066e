//! Replays the `eval_line` fuzz findings and seeds through the fuzz target's check and the
//! binary's own line parser, on stable Rust (the other targets replay in the library's tests).

#[path = "../src/eval_input.rs"]
#[allow(dead_code)]
mod eval_input;
#[path = "../../armdyn/tests/fuzz_check/mod.rs"]
mod fuzz_check;

use std::path::Path;

#[test]
fn eval_line_findings_and_seeds_replay_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut count = 0;
    for dir in [
        root.join("../armdyn/tests/data/fuzz-regressions/eval_line"),
        root.join("../../fuzz/seeds/eval_line"),
    ] {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for f in entries.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_file()) {
            let data = std::fs::read(&f).unwrap();
            fuzz_check::run("eval_line", &data, Some(&eval_input::parse_state));
            count += 1;
        }
    }
    assert!(count > 0, "no eval_line seeds");
}
