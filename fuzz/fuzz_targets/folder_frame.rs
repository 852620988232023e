//! Fuzz target `folder_frame`: see [`overshoot_fuzz::harness::folder_frame`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::folder_frame(data);
});
