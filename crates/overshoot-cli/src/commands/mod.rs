//! One module per subcommand.

pub mod mesh;
pub mod scene;
