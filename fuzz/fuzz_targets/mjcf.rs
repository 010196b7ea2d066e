#![no_main]
//! Fuzz target `mjcf`: see `crates/armdyn/tests/fuzz_check/mod.rs`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| armdyn_fuzz::check::mjcf(data));
