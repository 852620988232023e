//! `overshoot-cli scene <file>`: validate a scene and print it back.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct SceneArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Print the parsed scene as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: SceneArgs) -> Result<()> {
    let _ = (args.scene, args.json);
    anyhow::bail!("scene command: not wired yet (the scene module lands next)")
}
