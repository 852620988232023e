//! Fuzz target `mraw`: see [`overshoot_fuzz::harness::mraw`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::mraw(data);
});
