//! Shared code of the fuzz targets: [`container`] splits one fuzz input
//! into a selector and two byte strings (a header and a body), [`harness`]
//! runs one input through one reader of outside input and checks what it
//! must never do (panic, return non-finite numbers as a success).
//!
//! The same two files are compiled into the stable regression test
//! `crates/overshoot-core/tests/fuzz_regressions.rs` (by `#[path]`), so a
//! crash found here is replayed by `cargo test` exactly as the fuzzer ran it.

pub mod container;
pub mod harness;
