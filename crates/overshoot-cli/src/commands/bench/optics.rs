//! `overshoot-cli bench optics [scene]`: medians of the optics hot paths —
//! one pose (P1..P4 of every LED), the plane sweep, one rendered frame.

use super::median;
use crate::commands::optics::{emit, load_prescription};
use anyhow::Result;
use clap::Args;
use overshoot_core::optics::render::raster::Frame;
use overshoot_core::optics::render::{PoseHistory, Renderer, output::write_png};
use overshoot_core::optics::{
    EyePose, PlaneSweep, PurkinjeImage, SolverParams, sweep_plane, trace_pattern,
};
use overshoot_core::scene::Scene;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct BenchOpticsArgs {
    /// Scene file (default: the bundled porcine scene).
    pub scene: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// CPU time this thread has run, s (Linux `/proc/thread-self/schedstat`), so
/// figures can be told apart from waiting on a loaded machine.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Wall and CPU seconds of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let cpu0 = thread_cpu_s();
    let t = Instant::now();
    let out = f();
    let wall = t.elapsed().as_secs_f64();
    let cpu = cpu0.and_then(|c0| thread_cpu_s().map(|c1| c1 - c0));
    (out, wall, cpu)
}

pub fn run(args: BenchOpticsArgs) -> Result<()> {
    let (scene, rx) = match &args.scene {
        Some(path) => load_prescription(path)?,
        None => {
            let s = Scene::porcine_default();
            let rx = overshoot_core::optics::Prescription::from_scene(&s)?;
            (s, rx)
        }
    };
    let params = SolverParams::default();
    // 1. One pose, all four images of every LED: 200 poses spread over the sweep,
    //    timed in batches of 20; median of the per-pose time.
    let poses: Vec<EyePose> = (0..20)
        .map(|i| {
            let f = i as f64 / 19.0;
            EyePose::from_deg_mm(-4.0 + 8.0 * f, 1.0 - 2.0 * f, 0.0)
        })
        .collect();
    let mut spots = 0usize;
    let (mut per_pose, mut per_pose_cpu) = (Vec::new(), Vec::new());
    for _ in 0..30 {
        let (found, wall, cpu) = timed(|| {
            poses
                .iter()
                .map(|pose| {
                    let p = trace_pattern(&rx, pose, &PurkinjeImage::ALL, &params);
                    p.images.iter().map(|i| i.spots.len()).sum::<usize>()
                })
                .sum::<usize>()
        });
        spots += found;
        per_pose.push(wall / poses.len() as f64);
        per_pose_cpu.push(cpu.map(|c| c / poses.len() as f64));
    }
    let pose_us = median(per_pose) * 1e6;
    // schedstat advances in scheduler steps: use the mean over all batches.
    let pose_cpu_us = per_pose_cpu
        .iter()
        .copied()
        .sum::<Option<f64>>()
        .map(|total| total / per_pose_cpu.len() as f64 * 1e6);
    // 2. The plane sweep (9 × 9 poses, P1 and P4).
    let (mut sweeps, mut sweeps_cpu) = (Vec::new(), Vec::new());
    for _ in 0..7 {
        let (fit, wall, cpu) = timed(|| sweep_plane(&rx, &PlaneSweep::default(), &params));
        std::hint::black_box(fit?);
        sweeps.push(wall);
        sweeps_cpu.push(cpu);
    }
    let sweep_ms = median(sweeps) * 1e3;
    let sweep_cpu_ms = sweeps_cpu
        .iter()
        .copied()
        .sum::<Option<f64>>()
        .map(|total| total / sweeps_cpu.len() as f64 * 1e3);
    // 3. One rendered frame (render + noise + quantise), and PNG encoding apart.
    let renderer = Renderer::new(&scene)?;
    let history = PoseHistory::new(
        vec![0.0, 0.1],
        vec![EyePose::default(), EyePose::from_deg_mm(2.0, -0.3, 0.0)],
    )?;
    let mut frame = Frame::new(renderer.width, renderer.height);
    let mut pixels = Vec::new();
    let (mut render, mut encode) = (Vec::new(), Vec::new());
    let dir = std::env::temp_dir().join(format!("overshoot-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    for k in 0..21 {
        let t = Instant::now();
        let truth = renderer.render_frame(&history, k, 0.0, &mut frame);
        Renderer::quantize(&frame, renderer.params.png_bit_depth, &mut pixels);
        render.push(t.elapsed().as_secs_f64());
        std::hint::black_box(truth);
        let t = Instant::now();
        write_png(
            &dir.join("frame.png"),
            renderer.width,
            renderer.height,
            renderer.params.png_bit_depth,
            &pixels,
        )?;
        encode.push(t.elapsed().as_secs_f64());
    }
    std::fs::remove_dir_all(&dir).ok();
    // The optical part of a frame: spots and bundles at every exposure sample.
    let samples = renderer.params.exposure_samples as usize;
    let mut optical = Vec::new();
    for k in 0..21 {
        let t = Instant::now();
        for j in 0..samples {
            let pose = history.at((k * samples + j) as f64 * 1e-4);
            std::hint::black_box(renderer.spot_shapes(&pose));
        }
        optical.push(t.elapsed().as_secs_f64());
    }
    let optical_ms = median(optical) * 1e3;
    let render_ms = median(render) * 1e3;
    let png_ms = median(encode) * 1e3;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    if args.json {
        let out = json!({
            "pose_all_four_images_us": pose_us,
            "pose_all_four_images_cpu_us": pose_cpu_us,
            "plane_sweep_cpu_ms": sweep_cpu_ms,
            "load_average_1min": load,
            "leds": rx.leds_m.len(),
            "spots_found_per_pose": spots as f64 / (30.0 * poses.len() as f64),
            "plane_sweep_ms": sweep_ms,
            "plane_sweep_poses": 81,
            "render_frame_ms": render_ms,
            "render_frame_optical_part_ms": optical_ms,
            "exposure_samples": renderer.params.exposure_samples,
            "png_write_ms": png_ms,
            "frames_per_s_render_and_write": 1e3 / (render_ms + png_ms),
            "available_threads": threads,
            "profile": if cfg!(debug_assertions) { "debug" } else { "release" },
        });
        emit(&serde_json::to_string_pretty(&out)?)?;
        return Ok(());
    }
    let cpu =
        |v: Option<f64>, unit: &str| v.map_or(String::new(), |v| format!(", {v:.2} {unit} on CPU"));
    println!("optics bench (wall-clock medians; {threads} threads, load average {load})");
    println!(
        "  one pose, P1-P4 x {} LEDs:   {pose_us:8.1} us   (target < 50 us{})",
        rx.leds_m.len(),
        cpu(pose_cpu_us, "us mean")
    );
    println!(
        "  plane sweep, 81 poses:       {sweep_ms:8.2} ms   (target < 1000 ms{})",
        cpu(sweep_cpu_ms, "ms mean")
    );
    println!(
        "  one rendered frame:          {render_ms:8.2} ms   (target < 20 ms; {} exposure samples)",
        renderer.params.exposure_samples
    );
    println!("    of which spots + bundles:  {optical_ms:8.2} ms");
    println!("  PNG encode + write:          {png_ms:8.2} ms");
    println!(
        "  render + write:              {:8.1} frames/s (target >= 50)",
        1e3 / (render_ms + png_ms)
    );
    Ok(())
}
