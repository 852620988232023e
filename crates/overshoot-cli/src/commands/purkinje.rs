//! `overshoot-cli purkinje` and `purkinje-plane`: exact Purkinje spots, circle
//! centres and Δx_P4−P1 for one pose; the plane of the study's eq. 4.

use super::optics::{emit, load_prescription};
use anyhow::Result;
use clap::Args;
use overshoot_core::optics::render::{PoseHistory, Renderer, output::write_sequence};
use overshoot_core::optics::{
    EyePose, PlaneSweep, PurkinjeImage, SolverParams, globe_sensitivity, sweep_plane, trace_pattern,
};
use overshoot_core::progress::Progress;
use overshoot_core::scene::Scene;
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct PurkinjeArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Lens tilt about the pivot (CCW about +z), degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub tilt_deg: f64,
    /// Lens decentration along the eye's +x, mm.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub dec_mm: f64,
    /// Globe rotation relative to the camera (CCW about +z), degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub globe_deg: f64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub struct PlaneArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Poses per axis of the tilt × decentration grid.
    #[arg(long, default_value_t = 9)]
    pub steps: usize,
    /// Include every traced pose in the JSON.
    #[arg(long)]
    pub samples: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub struct RenderArgs {
    /// Scene file (TOML, `format = 1`).
    pub scene: PathBuf,
    /// Output directory for frame_00000.png… and metadata.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Number of frames.
    #[arg(long, default_value_t = 64)]
    pub frames: usize,
    /// Pose history CSV: `t_s,tilt_deg,dec_mm,globe_deg` per line (`#` comments and a
    /// header allowed). Without it: a demo ringing of the lens (20 Hz, 30 ms decay,
    /// tilt 2°, decentration −0.25 mm) with the globe facing the camera.
    #[arg(long)]
    pub history: Option<PathBuf>,
    /// Time of the first frame's exposure start, s.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub t0_s: f64,
}

fn check_finite(name: &str, v: f64) -> Result<()> {
    anyhow::ensure!(v.is_finite(), "--{name} must be a finite number, got {v}");
    Ok(())
}

pub fn run(args: PurkinjeArgs) -> Result<()> {
    check_finite("tilt-deg", args.tilt_deg)?;
    check_finite("dec-mm", args.dec_mm)?;
    check_finite("globe-deg", args.globe_deg)?;
    let (_, rx) = load_prescription(&args.scene)?;
    let pose = EyePose::from_deg_mm(args.tilt_deg, args.dec_mm, args.globe_deg);
    let pattern = trace_pattern(&rx, &pose, &PurkinjeImage::ALL, &SolverParams::default());
    let dx = pattern.dx_p4_p1_m();
    if args.json {
        let images: Vec<_> = pattern
            .images
            .iter()
            .map(|p| {
                json!({
                    "image": p.image,
                    "spots_mm": p.spots.iter().map(|s| json!({
                        "led": s.led,
                        "x_mm": s.position_m[0] * 1e3,
                        "z_mm": s.position_m[1] * 1e3,
                        "throughput": s.throughput,
                        "iterations": s.iterations,
                    })).collect::<Vec<_>>(),
                    "missing": p.missing.iter().map(|(led, why)| json!({"led": led, "reason": why})).collect::<Vec<_>>(),
                    "circle": p.circle.map(|c| json!({
                        "center_x_mm": c.center_m[0] * 1e3,
                        "center_z_mm": c.center_m[1] * 1e3,
                        "radius_mm": c.radius_m * 1e3,
                        "rms_residual_um": c.rms_residual_m * 1e6,
                    })),
                })
            })
            .collect();
        let out = json!({
            "tilt_deg": args.tilt_deg,
            "dec_mm": args.dec_mm,
            "globe_deg": args.globe_deg,
            "pivot": rx.pivot.name,
            "frame": "world (camera) x right, z up, at the eye, mm",
            "images": images,
            "dx_mm": dx.as_ref().ok().map(|d| d * 1e3),
            "dx_error": dx.as_ref().err().map(|e| e.to_string()),
        });
        emit(&serde_json::to_string_pretty(&out)?)?;
        return Ok(());
    }
    for p in &pattern.images {
        match p.circle {
            Some(c) => println!(
                "{:?}: {} spots, centre ({:+.5}, {:+.5}) mm, radius {:.5} mm",
                p.image,
                p.spots.len(),
                c.center_m[0] * 1e3,
                c.center_m[1] * 1e3,
                c.radius_m * 1e3
            ),
            None => println!("{:?}: {} spots, no circle", p.image, p.spots.len()),
        }
    }
    println!("dx_P4-P1 = {:+.6} mm", dx? * 1e3);
    Ok(())
}

pub fn run_plane(args: PlaneArgs) -> Result<()> {
    anyhow::ensure!(args.steps >= 2, "--steps must be at least 2");
    let (_, rx) = load_prescription(&args.scene)?;
    let params = SolverParams::default();
    let sweep = PlaneSweep {
        tilt_steps: args.steps,
        dec_steps: args.steps,
        ..PlaneSweep::default()
    };
    let fit = sweep_plane(&rx, &sweep, &params)?;
    let globe = globe_sensitivity(&rx, 2.0, &params)?;
    if args.json {
        let mut out = json!({
            "pivot": rx.pivot.name,
            "sweep": sweep,
            "poses": fit.samples.len(),
            "c0": fit.c0_mm,
            "c_tilt_mm_per_deg": fit.c_tilt_mm_per_deg,
            "c_dec": fit.c_dec,
            "r2": fit.r2,
            "worst_residual_mm": fit.worst_residual_mm,
            "paper": { "c0": -0.000112, "c_tilt_mm_per_deg": 0.01977, "c_dec": -1.097, "r2": 0.9999 },
            "globe_sensitivity": {
                "p1_mm_per_deg": globe.p1_mm_per_deg,
                "p4_mm_per_deg": globe.p4_mm_per_deg,
                "dx_mm_per_deg": globe.dx_mm_per_deg,
                "span_deg": globe.span_deg,
            },
        });
        if args.samples {
            out["samples"] = serde_json::to_value(&fit.samples)?;
        }
        emit(&serde_json::to_string_pretty(&out)?)?;
        return Ok(());
    }
    println!(
        "dx = {:+.6} {:+.6}*tilt[deg] {:+.6}*dec[mm]   (R2 {:.6}, worst residual {:.2e} mm, {} poses, pivot {})",
        fit.c0_mm,
        fit.c_tilt_mm_per_deg,
        fit.c_dec,
        fit.r2,
        fit.worst_residual_mm,
        fit.samples.len(),
        rx.pivot.name
    );
    println!("paper: dx = -0.000112 +0.01977*tilt -1.097*dec (R2 0.9999)");
    println!(
        "globe: P1 {:+.5} mm/deg, P4 {:+.5} mm/deg, P4-P1 {:+.5} mm/deg",
        globe.p1_mm_per_deg, globe.p4_mm_per_deg, globe.dx_mm_per_deg
    );
    Ok(())
}

/// Read `t_s,tilt_deg,dec_mm,globe_deg` lines.
fn read_history(path: &Path) -> Result<PoseHistory> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let (mut times, mut poses) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let numbers: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        match numbers {
            Ok(v) if v.len() == 4 && v.iter().all(|x| x.is_finite()) => {
                times.push(v[0]);
                poses.push(EyePose::from_deg_mm(v[1], v[2], v[3]));
            }
            Err(_) if times.is_empty() && poses.is_empty() && i == 0 => continue, // header
            _ => anyhow::bail!(
                "{}:{}: expected 4 finite numbers t_s,tilt_deg,dec_mm,globe_deg, got `{line}`",
                path.display(),
                i + 1
            ),
        }
    }
    PoseHistory::new(times, poses).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// The demo history: a damped 20 Hz ringing of the lens, sampled every 0.4 ms.
fn demo_history() -> PoseHistory {
    let (times, poses): (Vec<f64>, Vec<EyePose>) = (0..=625)
        .map(|i| {
            let t = i as f64 * 4e-4;
            let ring = (-t / 0.03).exp() * (std::f64::consts::TAU * 20.0 * t).sin();
            (t, EyePose::from_deg_mm(2.0 * ring, -0.25 * ring, 0.0))
        })
        .unzip();
    PoseHistory::new(times, poses).expect("demo times increase")
}

pub fn run_render(args: RenderArgs) -> Result<()> {
    check_finite("t0-s", args.t0_s)?;
    anyhow::ensure!(args.frames >= 1, "--frames must be at least 1");
    let scene = Scene::load(&args.scene)?;
    let renderer = Renderer::new(&scene)?;
    let history = match &args.history {
        Some(path) => read_history(path)?,
        None => demo_history(),
    };
    let start = std::time::Instant::now();
    let truth = write_sequence(
        &renderer,
        &history,
        args.t0_s,
        args.frames,
        &args.out,
        &Progress::none(),
    )?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "wrote {} frames ({}x{}, {}-bit) and metadata.json to {} in {:.2} s ({:.1} frames/s)",
        truth.len(),
        renderer.width,
        renderer.height,
        renderer.params.png_bit_depth,
        args.out.display(),
        secs,
        truth.len() as f64 / secs
    );
    Ok(())
}
