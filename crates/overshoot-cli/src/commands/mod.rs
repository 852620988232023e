//! One module per subcommand.

pub mod bench_fsi;
pub mod scene;
pub mod simulate;
