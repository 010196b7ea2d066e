#![no_main]
//! Fuzz target `eval_line`: the binary's eval line parser; see
//! `crates/armdyn/tests/fuzz_check/mod.rs`.

use std::sync::OnceLock;

static MODEL: OnceLock<armdyn::Model> = OnceLock::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let model = MODEL.get_or_init(armdyn_fuzz::check::csv_model);
    armdyn_fuzz::check::eval_line(model, data, armdyn_fuzz::eval_input::parse_state)
});
