//! Fuzz target `features_json`: see [`overshoot_fuzz::harness::features_json`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::features_json(data);
});
