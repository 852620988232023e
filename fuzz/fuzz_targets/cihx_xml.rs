//! Fuzz target `cihx_xml`: see [`overshoot_fuzz::harness::cihx_xml`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::cihx_xml(data);
});
