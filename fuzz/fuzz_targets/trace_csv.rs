//! Fuzz target `trace_csv`: see [`overshoot_fuzz::harness::trace_csv`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::trace_csv(data);
});
