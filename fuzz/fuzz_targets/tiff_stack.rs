//! Fuzz target `tiff_stack`: see [`overshoot_fuzz::harness::tiff_stack`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::tiff_stack(data);
});
