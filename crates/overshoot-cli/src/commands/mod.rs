//! One module per subcommand.

pub mod bench_optics;
pub mod optics;
pub mod purkinje;
pub mod mesh;
pub mod scene;
