//! The fuzz targets' checks, the very files the stable tests replay findings with.

#[path = "../../crates/armdyn/tests/fuzz_check/mod.rs"]
pub mod check;

#[path = "../../crates/armdyn-cli/src/eval_input.rs"]
pub mod eval_input;
