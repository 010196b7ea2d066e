//! Replays every fuzz finding and every seed of the corpus through the fuzz targets' own checks
//! (`fuzz_check/`), on stable Rust: `tests/data/fuzz-regressions/<target>/*` and
//! `fuzz/seeds/<target>/*`. A crash found by `scripts/fuzz.sh` is copied into the regression
//! folder of its target and stays fixed. (`eval_line` replays in the CLI's tests, beside its parser.)

mod fuzz_check;

use std::path::{Path, PathBuf};

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_file()).collect(),
        Err(_) => Vec::new(),
    };
    out.sort();
    out
}

fn replay(target: &str) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut count = 0;
    for dir in
        [root.join("tests/data/fuzz-regressions").join(target), root.join("../../fuzz/seeds").join(target)]
    {
        for f in files(&dir) {
            let data = std::fs::read(&f).unwrap();
            eprintln!("{}", f.display());
            fuzz_check::run(target, &data, None);
            count += 1;
        }
    }
    count
}

#[test]
fn fuzz_findings_and_seeds_replay_cleanly() {
    for target in fuzz_check::TARGETS {
        if target != "eval_line" {
            let n = replay(target);
            eprintln!("{target}: {n} inputs replayed");
        }
    }
}

/// The seeds exist (the replay above is not vacuous).
#[test]
fn every_target_has_seeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    for target in fuzz_check::TARGETS {
        assert!(!files(&root.join(target)).is_empty(), "no seeds for {target}");
    }
}
