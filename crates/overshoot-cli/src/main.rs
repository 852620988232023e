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
    /// Detect P1/P4 in a recording; write the trace CSV and the overshoot features.
    AnalyzeVideo(commands::analyze_video::AnalyzeVideoArgs),
    /// Benchmarks (`bench video`, `bench video-accuracy`).
    Bench(commands::bench_video::BenchArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Scene(args) => commands::scene::run(args),
        Command::AnalyzeVideo(args) => commands::analyze_video::run(args),
        Command::Bench(args) => commands::bench_video::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
