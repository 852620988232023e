//! Fuzz target `scene_toml`: see [`overshoot_fuzz::harness::scene_toml`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::scene_toml(data);
});
