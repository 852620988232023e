//! One module per subcommand.

pub mod analyze_video;
pub mod bench_video;
pub mod scene;
