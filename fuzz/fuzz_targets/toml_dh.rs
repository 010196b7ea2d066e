#![no_main]
//! Fuzz target `toml_dh`: see `crates/armdyn/tests/fuzz_check/mod.rs`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| armdyn_fuzz::check::toml_dh(data));
