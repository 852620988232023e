//! `overshoot-cli mesh`: mesh a scene's eye (or import a Gmsh file), print
//! the statistics, optionally write the mesh (`.vtu` or `.msh`), and time it.
//!
//! ```text
//! overshoot-cli mesh scenes/porcine_ex_vivo_2024.toml --preset paper --json
//! overshoot-cli mesh --import eye.msh --json
//! overshoot-cli mesh scenes/porcine_ex_vivo_2024.toml --preset paper --repeat 7
//! ```

use anyhow::{Context, Result, bail};
use clap::Args;
use overshoot_core::mesh::{self, MeshStats, TriMesh};
use overshoot_core::progress::Progress;
use overshoot_core::scene::{MeshPreset, Scene};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct MeshArgs {
    /// Scene file (TOML, `format = 1`); the bundled porcine eye when omitted.
    pub scene: Option<PathBuf>,
    /// Mesh preset: coarse or paper (default: the scene's `mesh.preset`).
    #[arg(long)]
    pub preset: Option<MeshPreset>,
    /// Read this Gmsh MSH 4.1 file instead of meshing a scene.
    #[arg(long, conflicts_with = "scene")]
    pub import: Option<PathBuf>,
    /// Write the mesh: `.vtu` (ParaView) or `.msh` (Gmsh 4.1).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Mesh this many times and report the median time (benchmark).
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Report {
    #[serde(flatten)]
    stats: MeshStats,
    /// Median wall time of one meshing (or import), seconds.
    seconds: f64,
    /// Every run's time when `--repeat` > 1.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    runs_seconds: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    preset: Option<MeshPreset>,
}

fn make(args: &MeshArgs) -> Result<(TriMesh, Option<MeshPreset>)> {
    if let Some(path) = &args.import {
        let mesh = mesh::gmsh::read_msh_file(path)?;
        return Ok((mesh, None));
    }
    let (scene, dir) = match &args.scene {
        Some(path) => (
            Scene::load(path)?,
            path.parent().map(PathBuf::from).unwrap_or_default(),
        ),
        None => (Scene::porcine_default(), PathBuf::from(".")),
    };
    let preset = args.preset.unwrap_or(scene.mesh.preset);
    let mesh = mesh::mesh_for_scene(&scene, &dir, preset, &Progress::none())?;
    let preset = scene.mesh.import.is_none().then_some(preset);
    Ok((mesh, preset))
}

pub fn run(args: MeshArgs) -> Result<()> {
    if args.repeat == 0 {
        bail!("--repeat must be at least 1");
    }
    let mut times = Vec::with_capacity(args.repeat);
    let mut result = None;
    for _ in 0..args.repeat {
        let start = Instant::now();
        let made = make(&args)?;
        times.push(start.elapsed().as_secs_f64());
        result = Some(made);
    }
    let (mesh, preset) = result.expect("at least one run");
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    if let Some(out) = &args.out {
        match out.extension().and_then(|e| e.to_str()) {
            Some("vtu") => mesh::vtu::write_vtu_file(&mesh, out)?,
            Some("msh") => mesh::gmsh::write_msh_file(&mesh, out)?,
            _ => bail!("--out {}: use a .vtu or .msh file name", out.display()),
        }
    }
    let report = Report {
        stats: mesh::stats(&mesh),
        seconds: median,
        runs_seconds: if args.repeat > 1 { times } else { Vec::new() },
        preset,
    };
    let mut text = String::new();
    if args.json {
        text = serde_json::to_string_pretty(&report).context("JSON")?;
        text.push('\n');
    } else {
        let s = &report.stats;
        text.push_str(&format!(
            "{} elements, {} nodes, quality min {:.3} mean {:.3}, {:.3} s{}\n",
            s.elements,
            s.nodes,
            s.quality_min,
            s.quality_mean,
            report.seconds,
            if args.repeat > 1 {
                format!(" (median of {})", args.repeat)
            } else {
                String::new()
            }
        ));
        for (name, r) in &s.regions {
            text.push_str(&format!(
                "  {name:<18} {:>7} elements {:>10.4} mm²\n",
                r.elements,
                r.area_m2 * 1e6
            ));
        }
    }
    // A closed pipe (`| head`) is not an error.
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(e.into()),
        _ => {}
    }
    Ok(())
}
