//! Fuzz target `folder_sidecar`: see [`overshoot_fuzz::harness::folder_sidecar`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::folder_sidecar(data);
});
