//! Fuzz target `param_spec`: see [`overshoot_fuzz::harness::param_spec`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::param_spec(data);
});
