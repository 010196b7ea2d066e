#![no_main]
//! Fuzz target `builder`: a model description from arbitrary structured input; see
//! `crates/armdyn/tests/fuzz_check/mod.rs`.

libfuzzer_sys::fuzz_target!(|input: armdyn_fuzz::check::BuilderInput| armdyn_fuzz::check::builder(&input));
