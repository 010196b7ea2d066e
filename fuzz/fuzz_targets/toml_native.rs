#![no_main]
//! Fuzz target `toml_native`: see `crates/armdyn/tests/fuzz_check/mod.rs`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| armdyn_fuzz::check::toml_native(data));
