//! Fuzz target `rotation_csv`: see [`overshoot_fuzz::harness::rotation_csv`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::rotation_csv(data);
});
