//! `overshoot-cli bench video`: detection throughput on rendered 1280×1024
//! 8-bit frames (median frames/s over several runs), in memory and streamed
//! end to end from an MRAW file (8/12/16-bit, `--bits`) or from any given
//! recording (`--recording`), with the decode-only rate beside it; `overshoot-cli bench video-accuracy`: RMS
//! Δx error versus noise, spot loss, blur, shape and clutter on frames with
//! exact truth, from the imaging test renderer (`--renderer test`) or the
//! physically traced optics renderer (`--renderer optics`, see
//! `overshoot_core::synth::accuracy`); with `--matrix`, the condition
//! matrix of issue 17 (`overshoot_core::imaging::conditions`: bit depth ×
//! container, noise, spot shape, P1 saturation, clutter, an intermittent
//! LED, motion blur, vignetting, all combined; RMS and bias of Δx and P1,
//! frames used, rejection reasons, Cramér–Rao bound, target met or not).

use super::median;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use overshoot_core::imaging::accuracy::standard_sweeps;
use overshoot_core::imaging::analyze::{default_workers, detect_frames, thread_count};
use overshoot_core::imaging::conditions::{MatrixRow, run_matrix, standard_conditions};
use overshoot_core::imaging::mraw::{HeaderKind, MrawWriter};
use overshoot_core::imaging::testrender::nominal_sequence_at_depth;
use overshoot_core::imaging::{
    AnalyzeOptions, DetectParams, Frame, MetadataOverrides, analyze_source, open_video,
};
use overshoot_core::synth::accuracy::{STUDY_CROP_PX, optics_sweeps};
use serde_json::json;
use std::time::Instant;

#[derive(Args)]
pub struct BenchVideoArgs {
    /// Distinct frames rendered (each run processes all of them).
    #[arg(long, default_value_t = 128)]
    pub frames: usize,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Skip the streamed MRAW measurement.
    #[arg(long)]
    pub no_mraw: bool,
    /// Bits per pixel of the rendered frames and of the MRAW file written for
    /// the streamed runs (8, 12, 16).
    #[arg(long, default_value_t = 8)]
    pub bits: u8,
    /// Worker threads of the streamed analysis (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub workers: usize,
    /// Stream this recording (folder, .cih/.cihx/.mraw, .tif) instead of
    /// rendering frames; skips the in-memory measurement.
    #[arg(long)]
    pub recording: Option<std::path::PathBuf>,
    /// Keep the rendered MRAW recording at this stem (`STEM.mraw` + `.cih`).
    #[arg(long)]
    pub keep_mraw: Option<std::path::PathBuf>,
    #[arg(long)]
    pub json: bool,
}

/// Which renderer makes the frames of the accuracy study.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AccuracyRenderer {
    /// imaging::testrender: Gaussian, top-hat and ring spots, Gaussian blur.
    Test,
    /// optics::render: traced P1–P4 spots of the scene, sensor noise, 8-bit.
    Optics,
}

#[derive(Args)]
pub struct BenchAccuracyArgs {
    /// Frames per case.
    #[arg(long, default_value_t = 200)]
    pub frames: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Millimetres per pixel at the eye (study: 0.02; test renderer only, the
    /// optics renderer takes it from the scene's camera).
    #[arg(long, default_value_t = 0.02)]
    pub mm_per_px: f64,
    /// Renderer of the frames.
    #[arg(long, value_enum, default_value = "test")]
    pub renderer: AccuracyRenderer,
    /// Scene of the optics renderer (default: the bundled porcine scene).
    #[arg(long)]
    pub scene: Option<std::path::PathBuf>,
    /// Run the condition matrix (test renderer, every cell written to its
    /// container and read back) instead of the sweeps.
    #[arg(long)]
    pub matrix: bool,
    /// Only the matrix cells whose group or label contains this text.
    #[arg(long)]
    pub only: Option<String>,
    #[arg(long)]
    pub json: bool,
}

/// CPU time (user + system) of this process [s], from /proc/self/stat
/// (Linux; USER_HZ = 100). `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Timed runs over one recording streamed from its file: decode only (one
/// thread, `read_frame_into`) and the full analysis (`analyze_source`).
struct Streamed {
    read_fps: Vec<f64>,
    analyze_fps: Vec<f64>,
    accepted: usize,
}

fn stream_runs(path: &std::path::Path, runs: usize, workers: usize) -> Result<Streamed> {
    let overrides = MetadataOverrides::default();
    let mut s = Streamed {
        read_fps: Vec::new(),
        analyze_fps: Vec::new(),
        accepted: 0,
    };
    let opts = AnalyzeOptions {
        workers,
        ..AnalyzeOptions::default()
    };
    for _ in 0..runs {
        let mut src = open_video(path, &overrides)?;
        let n = src.frame_count();
        let mut frame = Frame::empty();
        let t = Instant::now();
        for i in 0..n {
            src.read_frame_into(i, &mut frame)?;
        }
        s.read_fps.push(n as f64 / t.elapsed().as_secs_f64());
        let mut src = open_video(path, &overrides)?;
        let t = Instant::now();
        let d = analyze_source(src.as_mut(), &opts, &mut |_, _| {}, None);
        s.analyze_fps
            .push(d.len() as f64 / t.elapsed().as_secs_f64());
        s.accepted = d.iter().filter(|d| d.dx_px.is_some()).count();
    }
    Ok(s)
}

/// Write the frames as an MRAW recording at `stem` (header path returned).
fn write_mraw(stem: &std::path::Path, frames: &[Frame], bits: u8) -> Result<std::path::PathBuf> {
    let mut w = MrawWriter::create(stem, 1280, 1024, bits, 640.0, HeaderKind::Cih)?;
    for f in frames {
        w.write_frame(f)?;
    }
    Ok(w.finish()?.1)
}

pub fn video(a: BenchVideoArgs) -> Result<()> {
    anyhow::ensure!(
        a.frames >= 1 && a.runs >= 1,
        "--frames and --runs must be ≥ 1"
    );
    let threads = thread_count();
    let workers = match a.workers {
        0 => default_workers(),
        w => w,
    };
    let p = DetectParams::default();
    let mut mem_fps = Vec::new();
    let mut cpu_fps = Vec::new();
    let mut ok = 0;
    let mut streamed = None;
    if let Some(rec) = &a.recording {
        streamed = Some(stream_runs(rec, a.runs, workers)?);
    } else {
        anyhow::ensure!([8, 12, 16].contains(&a.bits), "--bits must be 8, 12 or 16");
        // Rendered at the container depth, so that a 12/16-bit recording
        // holds 12/16-bit data (not 8-bit values shifted up).
        let frames = nominal_sequence_at_depth(a.frames, a.bits);
        for _ in 0..a.runs {
            let c0 = cpu_seconds();
            let t = Instant::now();
            let dets = detect_frames(&frames, &p);
            mem_fps.push(a.frames as f64 / t.elapsed().as_secs_f64());
            if let (Some(c0), Some(c1)) = (c0, cpu_seconds()) {
                cpu_fps.push(a.frames as f64 / (c1 - c0).max(0.01));
            }
            ok = dets.iter().filter(|d| d.dx_px.is_some()).count();
        }
        if !a.no_mraw {
            let tmp =
                std::env::temp_dir().join(format!("overshoot-bench-video-{}", std::process::id()));
            let stem = match &a.keep_mraw {
                Some(s) => s.clone(),
                None => {
                    std::fs::create_dir_all(&tmp)?;
                    tmp.join("bench")
                }
            };
            let cih = write_mraw(&stem, &frames, a.bits)?;
            streamed = Some(stream_runs(&cih, a.runs, workers)?);
            if a.keep_mraw.is_none() {
                std::fs::remove_dir_all(&tmp)
                    .with_context(|| format!("removing {}", tmp.display()))?;
            }
        }
    }
    let m_cpu = (!cpu_fps.is_empty()).then(|| median(cpu_fps.clone()));
    let m_mem = (!mem_fps.is_empty()).then(|| median(mem_fps.clone()));
    let m_read = streamed.as_ref().map(|s| median(s.read_fps.clone()));
    let m_stream = streamed.as_ref().map(|s| median(s.analyze_fps.clone()));
    // The real path is the streamed one when it was measured.
    let verdict = m_stream.or(m_mem).unwrap_or(0.0) >= 640.0;
    let source = match &a.recording {
        Some(r) => r.display().to_string(),
        None => format!("rendered 1280x1024, MRAW {}-bit", a.bits),
    };
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "frame": format!("1280x1024 {}-bit, nominal render (2 rings, P2, P3, 2 strays)", a.bits),
                "source": source,
                "frames": a.frames, "runs": a.runs, "threads": threads,
                "stream_workers": workers,
                "accepted_frames": ok,
                "in_memory_fps": mem_fps, "in_memory_fps_median": m_mem,
                "frames_per_cpu_second_median": m_cpu,
                "load_average_1min": load_average(),
                "stream_read_fps": streamed.as_ref().map(|s| s.read_fps.clone()),
                "stream_read_fps_median": m_read,
                "mraw_stream_fps": streamed.as_ref().map(|s| s.analyze_fps.clone()),
                "mraw_stream_fps_median": m_stream,
                "stream_accepted_frames": streamed.as_ref().map(|s| s.accepted),
                "camera_rate_met": verdict,
            }))?
        );
        return Ok(());
    }
    println!(
        "bench video: {source}, {} runs, {threads} threads in memory, {workers} stream workers; load average {}",
        a.runs,
        load_average().map_or("?".into(), |l| format!("{l:.1}"))
    );
    if let Some(m) = m_mem {
        println!("  detected in {ok}/{} frames", a.frames);
        println!(
            "  in memory      median {m:.0} frames/s  (runs: {})",
            fmt_list(&mem_fps)
        );
    }
    if let Some(c) = m_cpu {
        println!(
            "  per CPU-second median {c:.0} frames (×{threads} threads = {:.0} frames/s if the cores were free)",
            c * threads as f64,
        );
    }
    if let (Some(s), Some(r), Some(m)) = (&streamed, m_read, m_stream) {
        println!(
            "  decode only    median {r:.0} frames/s  (1 thread; runs: {})",
            fmt_list(&s.read_fps)
        );
        println!(
            "  streamed       median {m:.0} frames/s  (file → decode → detect → ordered rows; runs: {}; detected in {} frames)",
            fmt_list(&s.analyze_fps),
            s.accepted
        );
    }
    println!(
        "  camera rate 640 frames/s ({}): {}",
        if m_stream.is_some() {
            "streamed"
        } else {
            "in memory"
        },
        if verdict { "met" } else { "NOT met" }
    );
    Ok(())
}

/// 1-minute load average (Linux), to judge wall-clock figures on a shared machine.
fn load_average() -> Option<f64> {
    super::load_averages().map(|l| l[0])
}

fn fmt_list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.0}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The condition matrix (`--matrix`).
fn matrix(a: &BenchAccuracyArgs) -> Result<()> {
    let conds: Vec<_> = standard_conditions()
        .into_iter()
        .filter(|c| {
            a.only
                .as_deref()
                .is_none_or(|o| c.group.contains(o) || c.label.contains(o))
        })
        .collect();
    anyhow::ensure!(!conds.is_empty(), "no matrix cell matches --only");
    let dir = std::env::temp_dir().join(format!("overshoot-matrix-{}", std::process::id()));
    let t0 = Instant::now();
    let rows = run_matrix(&conds, a.frames, a.seed, a.mm_per_px, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    let rows = rows?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "bench video-accuracy --matrix: {} frames per cell, seed {}, {} mm/px, imaging::testrender \
         frames written to their container and read back ({:.0} s)",
        a.frames,
        a.seed,
        a.mm_per_px,
        t0.elapsed().as_secs_f64()
    );
    let mut group = String::new();
    let o = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
    for r in &rows {
        if r.group != group {
            group = r.group.clone();
            println!("\n{group}");
            println!(
                "  {:<58} {:>6} {:>8} {:>8} {:>6} {:>8} {:>8} {:>14} {:>8}",
                "cell",
                "used",
                "RMS Δx",
                "bias Δx",
                "CRB",
                "RMS P1",
                "bias P1",
                "no_ring/p4/fit",
                "target"
            );
        }
        println!(
            "  {:<58} {:>5.1}% {:>8.3} {:>+8.3} {:>6} {:>8.3} {:>+8.3} {:>14} {:>8}",
            r.label,
            100.0 * r.share_used(),
            r.rms_dx_um,
            r.bias_dx_um,
            o(r.crb_dx_um),
            r.rms_p1_um,
            r.bias_p1_um,
            format!(
                "{}/{}/{}",
                r.rejections.no_ring, r.rejections.no_p4, r.rejections.poor_fit
            ),
            verdict(r)
        );
    }
    let missed = rows.iter().filter(|r| !r.meets_target(0.0)).count();
    println!(
        "\n(µm at the eye; CRB = Cramér–Rao bound of Δx, — where P1 clips; targets: clean RMS ≤ 1.5, \
         |bias| ≤ 0.3, noisy RMS ≤ 1.5 + 2·CRB, combined RMS ≤ 4, all ≥ 95 % used)\n{} of {} cells \
         meet their target",
        rows.len() - missed,
        rows.len()
    );
    Ok(())
}

fn verdict(r: &MatrixRow) -> String {
    let t = match r.target {
        overshoot_core::imaging::conditions::Target::Clean => "clean",
        overshoot_core::imaging::conditions::Target::Noisy => "noisy",
        overshoot_core::imaging::conditions::Target::Combined => "comb.",
        overshoot_core::imaging::conditions::Target::Stress => "stress",
    };
    format!("{t} {}", if r.meets_target(0.0) { "ok" } else { "MISS" })
}

pub fn accuracy(a: BenchAccuracyArgs) -> Result<()> {
    anyhow::ensure!(a.frames >= 1, "--frames must be ≥ 1");
    if a.matrix {
        return matrix(&a);
    }
    let (sweeps, source) = match a.renderer {
        AccuracyRenderer::Test => (
            standard_sweeps(a.frames, a.seed, a.mm_per_px),
            format!("{} mm/px, truth from imaging::testrender", a.mm_per_px),
        ),
        AccuracyRenderer::Optics => {
            let scene = match &a.scene {
                Some(p) => overshoot_core::scene::Scene::load(p)?,
                None => overshoot_core::scene::Scene::porcine_default(),
            };
            let (w, h) = STUDY_CROP_PX;
            (
                optics_sweeps(&scene, a.frames, a.seed)?,
                format!(
                    "{w}×{h} crops of scene `{}`, truth from optics::render (exposure-mean circles)",
                    scene.name
                ),
            )
        }
    };
    if a.json {
        let j: Vec<_> = sweeps
            .iter()
            .map(|(t, rows)| json!({"sweep": t, "rows": rows}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(());
    }
    println!(
        "bench video-accuracy: {} frames per case, {source}",
        a.frames
    );
    for (title, rows) in sweeps {
        println!("\n{title}");
        println!(
            "  {:<44} {:>9} {:>10} {:>9} {:>10} {:>9} {:>6} {:>9} {:>9}",
            "case",
            "accepted",
            "RMS px",
            "RMS µm",
            "bias px",
            "max px",
            "conf",
            "P1 x px",
            "P4 x px"
        );
        let spot = |v: Option<f64>| v.map_or("—".to_string(), |e| format!("{e:.4}"));
        for r in rows {
            println!(
                "  {:<44} {:>4}/{:<4} {:>10.4} {:>9.3} {:>10.4} {:>9.4} {:>6.2} {:>9} {:>9}",
                r.label,
                r.accepted,
                r.frames,
                r.rms_dx_px,
                r.rms_dx_um,
                r.bias_dx_px,
                r.max_abs_dx_px,
                r.mean_confidence,
                spot(r.rms_p1_x_px),
                spot(r.rms_p4_x_px)
            );
        }
    }
    Ok(())
}
