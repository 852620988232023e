//! One module per subcommand.

pub mod optics;
pub mod purkinje;
pub mod scene;
