//! `overshoot-cli bench mesh [scene]`: median wall time of the built-in eye's
//! mesh for both presets (geometry + discretisation + refinement + smoothing +
//! validation), with the element count and quality of the result.

use anyhow::Result;
use clap::Args;
use overshoot_core::mesh;
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct BenchMeshArgs {
    /// Scene file (default: the bundled porcine scene).
    pub scene: Option<PathBuf>,
    /// Runs per preset (the median is reported).
    #[arg(long, default_value_t = 7)]
    pub repeat: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: BenchMeshArgs) -> Result<()> {
    let scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::porcine_default(),
    };
    let repeat = args.repeat.max(1);
    let mut rows = Vec::new();
    for (name, preset) in [("coarse", MeshPreset::Coarse), ("paper", MeshPreset::Paper)] {
        let mut times = Vec::with_capacity(repeat);
        let mut last = None;
        for _ in 0..repeat {
            let start = Instant::now();
            let m = mesh::generate_eye_mesh(&scene, preset, &Progress::none())?;
            times.push(start.elapsed().as_secs_f64());
            last = Some(m);
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        let s = mesh::stats(&last.expect("at least one run"));
        if !args.json {
            println!(
                "mesh {name:<6} {:>6} elements {:>6} nodes  quality min {:.3} mean {:.3}  median {:.3} s (min {:.3}, max {:.3}, {repeat} runs)",
                s.elements,
                s.nodes,
                s.quality_min,
                s.quality_mean,
                median,
                times[0],
                times[times.len() - 1]
            );
        }
        rows.push(json!({
            "preset": name,
            "elements": s.elements,
            "nodes": s.nodes,
            "quality_min": s.quality_min,
            "quality_mean": s.quality_mean,
            "median_seconds": median,
            "min_seconds": times[0],
            "max_seconds": times[times.len() - 1],
            "runs": repeat,
        }));
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "mesh": rows }))?
        );
    }
    Ok(())
}
