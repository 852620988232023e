//! Fuzz target `case_toml`: see [`overshoot_fuzz::harness::case_toml`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::case_toml(data);
});
