//! Fuzz target `stage_log`: see [`overshoot_fuzz::harness::stage_log`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::stage_log(data);
});
