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
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Scene(args) => commands::scene::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
