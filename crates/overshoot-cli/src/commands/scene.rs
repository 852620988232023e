//! `overshoot-cli scene <file>`: validate a scene and print what it holds.
//!
//! Exit status 0 when the scene loads; otherwise every problem is printed
//! with file, line, field and allowed range, and the status is 1.

use anyhow::Result;
use clap::Args;
use overshoot_core::scene::Scene;
use std::path::PathBuf;

#[derive(Args)]
pub struct SceneArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Print the parsed scene as JSON (values as written, with their units).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: SceneArgs) -> Result<()> {
    let scene = Scene::load(&args.scene)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&scene)?);
    } else {
        println!(
            "{}: valid scene \"{}\" (format {})",
            args.scene.display(),
            scene.name,
            scene.format
        );
    }
    Ok(())
}
