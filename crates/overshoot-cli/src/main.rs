//! `overshoot-cli`: the headless command line over `overshoot-core`.
//!
//! Every subcommand lives in its own file under `commands/`; each prints
//! human-readable text by default and one JSON object with `--json`.

mod commands;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "overshoot-cli",
    version,
    about = "Overshoot: lens-overshooting lab, headless"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a scene file and print its parameters.
    Scene(commands::scene::SceneArgs),
    /// Print the optical prescription derived from a scene (mm, for other optical software).
    Optics(commands::optics::OpticsArgs),
    /// Exact Purkinje spots, circle centres and dx_P4-P1 for one lens/globe pose.
    Purkinje(commands::purkinje::PurkinjeArgs),
    /// Sweep tilt and decentration and fit the plane of the study's eq. 4.
    PurkinjePlane(commands::purkinje::PlaneArgs),
    /// Render camera frames (PNG sequence + metadata.json) of the Purkinje pattern for a pose history.
    PurkinjeRender(commands::purkinje::RenderArgs),
    /// P4-P1 trace of a simulated run (lens_pose.csv) by the exact tracer and the eq. 4 plane.
    PurkinjeTrace(commands::purkinje_trace::PurkinjeTraceArgs),
    /// Synthetic experiment: FSI run, rendered recording with noise, and its truth apart.
    Synth(commands::synth::SynthArgs),
    /// Mesh a scene's eye (or import a Gmsh file) and print the statistics.
    Mesh(commands::mesh::MeshArgs),
    /// Detect P1/P4 in a recording; write the trace CSV and the overshoot features.
    AnalyzeVideo(commands::analyze_video::AnalyzeVideoArgs),
    /// Fit scene values (zonular modulus, damping, ...) to a recorded Δx trace.
    Fit(commands::fit::FitArgs),
    /// Diagnose the sim-to-real gap: where, which effect term, how much.
    Diagnose(commands::diagnose::DiagnoseArgs),
    /// Run the FSI solver on a scene or a case file and write CSV/JSON/ParaView output.
    Simulate(commands::simulate::SimulateArgs),
    /// List the model's terms and the diagnosis's effect terms with their scene keys.
    Terms(commands::terms::TermsArgs),
    /// Benchmarks printing medians (`bench optics`, `bench video`, `bench video-accuracy`, ...).
    Bench(commands::bench::BenchArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Scene(args) => commands::scene::run(args),
        Command::Optics(args) => commands::optics::run(args),
        Command::Purkinje(args) => commands::purkinje::run(args),
        Command::PurkinjePlane(args) => commands::purkinje::run_plane(args),
        Command::PurkinjeRender(args) => commands::purkinje::run_render(args),
        Command::PurkinjeTrace(args) => commands::purkinje_trace::run(args),
        Command::Synth(args) => commands::synth::run(args),
        Command::Mesh(args) => commands::mesh::run(args),
        Command::AnalyzeVideo(args) => commands::analyze_video::run(args),
        Command::Fit(args) => commands::fit::run(args),
        Command::Diagnose(args) => commands::diagnose::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Terms(args) => commands::terms::run(args),
        Command::Bench(args) => commands::bench::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
