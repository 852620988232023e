//! Fuzz target `gmsh_msh`: see [`overshoot_fuzz::harness::gmsh_msh`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = overshoot_fuzz::harness::gmsh_msh(data);
});
