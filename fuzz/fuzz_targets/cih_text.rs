//! Fuzz target `cih_text`: see [`overshoot_fuzz::harness::cih_text`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::cih_text(data);
});
