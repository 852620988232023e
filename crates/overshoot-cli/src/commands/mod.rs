//! One module per subcommand.

pub mod analyze_video;
pub mod bench;
pub mod diagnose;
pub mod fit;
pub mod mesh;
pub mod optics;
pub mod purkinje;
pub mod purkinje_trace;
pub mod scene;
pub mod simulate;
pub mod simulate_output;
pub mod synth;
pub mod terms;
