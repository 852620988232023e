//! `overshoot-cli analyze-video <path>`: detect P1/P4 in every frame of a
//! recording, write the per-frame trace CSV, align to the end of the
//! rotation and print the overshoot features with uncertainties.
//!
//! CSV columns: `frame,t_s,t_from_stop_s,dx_mm,sigma_dx_mm,p1_x_mm,p1_y_mm,
//! p4_x_mm,p4_y_mm,n_p1,n_p4,confidence,status,globe_deg,dx_lens_mm`
//! (positions in mm at the eye from the image origin, top-left; empty where
//! not measured; P1 is kept whenever its ring is found, even if the frame is
//! rejected for P4). `globe_deg` is the globe's angle from its rest
//! orientation read from the P1 track, `dx_lens_mm` the trace with the
//! globe's share taken out (`signal::globe`; slopes from the optics of
//! `--scene`, default the bundled porcine eye).
//!
//! Before the run the significant bit depth is stated by the recording or
//! inferred from a few frames (`imaging::depth`) and printed; after it, when
//! at least half of the frames are rejected, `imaging::diagnose` names the
//! stage that failed, the numbers it saw and the `--params` fragment that
//! would help.

use anyhow::{Context, Result};
use clap::Args;
use overshoot_core::imaging::depth::{DepthOrigin, recording_depth};
use overshoot_core::imaging::diagnose::diagnose;
use overshoot_core::imaging::{
    AnalyzeOptions, Calibration, DetectParams, FrameDetection, MetadataOverrides, RecordedTraces,
    Rejection, analyze_recording, analyze_source, open_video,
};
use overshoot_core::optics::{Prescription, SolverParams, globe_sensitivity};
use overshoot_core::scene::Scene;
use overshoot_core::signal::align::{P1StopParams, StopEstimate, stop_from_log_file, stop_from_p1};
use overshoot_core::signal::globe::{GlobeSeparation, GlobeSlopes, separate_globe};
use overshoot_core::signal::uncertainty::{bootstrap, stats_of};
use overshoot_core::signal::{FeatureParams, Trace, compute_features};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

#[derive(Args)]
pub struct AnalyzeVideoArgs {
    /// Recording: folder of frames, .cih/.cihx/.mraw, or multi-page .tif.
    pub path: PathBuf,
    /// Frame rate [frames/s] (overrides the file).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Sensor pixel pitch [µm] (overrides the file).
    #[arg(long)]
    pub pixel_pitch_um: Option<f64>,
    /// Camera magnification (overrides the file).
    #[arg(long)]
    pub magnification: Option<f64>,
    /// Time of the first frame [s] (overrides the file).
    #[arg(long)]
    pub start_time_s: Option<f64>,
    /// Per-frame trace CSV to write.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object (features, uncertainties, frames used/rejected).
    #[arg(long)]
    pub json: bool,
    /// Stage log CSV (`t_s` and `omega_deg_s` or `theta_deg`) for t_stop.
    #[arg(long)]
    pub stage_log: Option<PathBuf>,
    /// Offset added to stage-log times to get camera times [s].
    #[arg(long, default_value_t = 0.0)]
    pub stage_offset_s: f64,
    /// Give t_stop directly [s, camera clock].
    #[arg(long)]
    pub t_stop_s: Option<f64>,
    /// Detector parameters (JSON of `DetectParams`; missing fields default).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Bootstrap replicates for the uncertainties (0 = none).
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
    /// No progress line on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Further recordings of the same experiment (repeatable): their features
    /// give the spread over recordings (aligned from their own P1 tracks).
    #[arg(long = "repeat")]
    pub repeats: Vec<PathBuf>,
    /// Scene whose optics give the P1 and Δx slopes with the globe angle
    /// (for `globe_deg`, `dx_lens_mm`); default the bundled porcine eye.
    #[arg(long)]
    pub scene: Option<PathBuf>,
}

/// The globe slopes of the scene's optics (±1° line fit).
fn globe_slopes(scene: Option<&std::path::Path>) -> Result<GlobeSlopes> {
    let scene = match scene {
        Some(p) => Scene::load(p)?,
        None => Scene::porcine_default(),
    };
    let rx = Prescription::from_scene(&scene)?;
    let g = globe_sensitivity(&rx, 1.0, &SolverParams::default())?;
    Ok(GlobeSlopes {
        p1_mm_per_deg: g.p1_mm_per_deg,
        dx_mm_per_deg: g.dx_mm_per_deg,
    })
}

/// Features of another recording of the same experiment.
fn repeat_features(
    path: &std::path::Path,
    overrides: &MetadataOverrides,
    opts: &AnalyzeOptions,
) -> Result<overshoot_core::signal::Features> {
    let mut source = open_video(path, overrides)?;
    let (cal, _) = Calibration::from_metadata(source.metadata());
    cal.validate()?;
    let dets = analyze_source(source.as_mut(), opts, &mut |_, _| {}, None);
    let traces = RecordedTraces::from_detections(&dets, &cal)?;
    let stop = stop_from_p1(&traces.p1_x, &P1StopParams::default())
        .ok()
        .map(|s| s.t_stop_s);
    compute_features(&traces.dx, stop, &FeatureParams::default())
        .with_context(|| format!("features of {}", path.display()))
}

pub fn run(args: AnalyzeVideoArgs) -> Result<()> {
    let overrides = MetadataOverrides {
        fps: args.fps,
        pixel_pitch_um: args.pixel_pitch_um,
        magnification: args.magnification,
        start_time_s: args.start_time_s,
    };
    // The imaging errors already name the file, frame and byte.
    let mut source = open_video(&args.path, &overrides)?;
    let meta = source.metadata().clone();
    let (cal, defaulted) = Calibration::from_metadata(&meta);
    cal.validate()?;
    let mut params: DetectParams = match &args.params {
        Some(p) => serde_json::from_str(
            &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
        )
        .with_context(|| format!("parsing detector parameters {}", p.display()))?,
        None => DetectParams::default(),
    };
    if !defaulted.is_empty() && !args.quiet {
        eprintln!(
            "note: {} not in the recording; using the study defaults ({} fps, {} µm, {}×)",
            defaulted.join(", "),
            cal.fps,
            cal.pixel_pitch_um,
            cal.magnification
        );
    }
    let depth = recording_depth(source.as_mut());
    if params.spots.sample_layout.is_none() {
        params.spots.sample_layout = Some(depth.layout);
    }
    if depth.origin == DepthOrigin::Inferred && !args.quiet {
        eprintln!("note: {}", depth.describe());
    }
    let opts = AnalyzeOptions {
        params,
        ..AnalyzeOptions::default()
    };
    let quiet = args.quiet;
    let mut progress = |done: usize, total: usize| {
        if !quiet {
            eprint!(
                "\ranalyze-video: {done}/{total} frames ({}%)",
                100 * done / total.max(1)
            );
            let _ = std::io::stderr().flush();
        }
    };
    let t0 = std::time::Instant::now();
    let analysis = analyze_recording(source.as_mut(), &opts, &mut progress, None);
    let secs = t0.elapsed().as_secs_f64();
    if !quiet {
        eprintln!(
            " done in {secs:.2} s ({:.0} frames/s)",
            analysis.detections.len() as f64 / secs.max(1e-9)
        );
    }
    // Said even with --quiet: the trace is shorter than the recording.
    if let Some(note) = analysis.truncation_note() {
        eprintln!("warning: {note}");
    }
    let dets = analysis.into_rows();
    let mm = cal.mm_per_px();
    let traces = RecordedTraces::from_detections(&dets, &cal)?;
    let (dx, p1x, times) = (&traces.dx, &traces.p1_x, &traces.dx.t_s);
    // Alignment.
    let stop: Option<StopEstimate> = if let Some(t) = args.t_stop_s {
        Some(StopEstimate {
            t_stop_s: t,
            method: "given".into(),
            peak_speed: f64::NAN,
            ramp_samples: 0,
        })
    } else if let Some(log) = &args.stage_log {
        let mut s = stop_from_log_file(log, 0.01)?;
        s.t_stop_s += args.stage_offset_s;
        Some(s)
    } else {
        match stop_from_p1(p1x, &P1StopParams::default()) {
            Ok(s) => Some(s),
            Err(e) => {
                if !quiet {
                    eprintln!("note: no alignment ({e}); feature times are from the first frame");
                }
                None
            }
        }
    };
    let t_ref = stop.as_ref().map(|s| s.t_stop_s);
    let slopes = globe_slopes(args.scene.as_deref())?;
    // the globe at rest over the features' baseline window (last 50 ms)
    let globe = separate_globe(p1x, dx, slopes, 0.05, t_ref);
    if let (Err(e), false) = (&globe, quiet) {
        eprintln!("note: no globe track ({e})");
    }
    let globe = globe.ok();
    if let Some(out) = &args.out {
        write_csv(out, &dets, &traces, t_ref, globe.as_ref())?;
    }
    let fp = FeatureParams::default();
    let features = compute_features(dx, t_ref, &fp);
    let lens_features = globe.as_ref().map(|g| {
        Trace::new(times.clone(), g.dx_lens_mm.clone())
            .and_then(|tr| compute_features(&tr, t_ref, &fp))
    });
    let unc = match (&features, args.bootstrap) {
        (Ok(_), n) if n >= 2 => bootstrap(dx, t_ref, &fp, n, 3, 1).ok(),
        _ => None,
    };
    let mut all_features: Vec<overshoot_core::signal::Features> =
        features.iter().cloned().collect();
    for p in &args.repeats {
        if !quiet {
            eprintln!("analyze-video: repeat {}", p.display());
        }
        all_features.push(repeat_features(p, &overrides, &opts)?);
    }
    let repeat_stats = (!args.repeats.is_empty()).then(|| stats_of(&all_features, "recordings"));
    let rejected: Vec<_> = dets
        .iter()
        .filter_map(|d| {
            d.rejection
                .as_ref()
                .map(|r| json!({"frame": d.index, "reason": r}))
        })
        .collect();
    let used = dets.iter().filter(|d| d.dx_px.is_some()).count();
    let diagnosis = diagnose(source.as_mut(), &dets, &opts.params);
    if args.json {
        let j = json!({
            "source": args.path.display().to_string(),
            "metadata": meta,
            "calibration": cal,
            "calibration_defaulted": defaulted,
            "mm_per_px": mm,
            "frames_total": dets.len(),
            "frames_used": used,
            "frames_rejected": rejected,
            "rejection_counts": diagnosis.counts,
            "diagnosis": diagnosis.stage.is_some().then_some(&diagnosis),
            "sample_depth": depth,
            "alignment": stop,
            "features": features.as_ref().ok(),
            "features_error": features.as_ref().err().map(|e| e.to_string()),
            "uncertainty": unc,
            "recordings": 1 + args.repeats.len(),
            "spread_over_recordings": repeat_stats,
            "globe": globe.as_ref().map(|g| json!({
                "slopes": g.slopes,
                "p1_rest_mm": g.p1_rest_mm,
                "peak_after_stop_deg": g.peak_after_deg,
            })),
            "features_lens_only": lens_features.as_ref().and_then(|f| f.as_ref().ok()),
            "analysis_s": secs,
            "csv": args.out.as_ref().map(|p| p.display().to_string()),
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        println!(
            "recording   {} ({} frames, {}×{} px, {}-bit)",
            args.path.display(),
            meta.frame_count,
            meta.width_px,
            meta.height_px,
            meta.bit_depth
        );
        println!("bit depth   {}", depth.describe());
        println!("calibration {} fps, {:.4} mm/px", cal.fps, mm);
        let c = &diagnosis.counts;
        println!(
            "frames      {used} used, {} rejected (no_ring {}, no_p4 {}, poor_fit {}, read_error {})",
            rejected.len(),
            c.no_ring,
            c.no_p4,
            c.poor_fit,
            c.read_error
        );
        if let Some(stage) = diagnosis.stage {
            println!("diagnosis   most frames fail at: {stage:?}");
            for f in &diagnosis.findings {
                println!("  seen:     {f}");
            }
            for s in &diagnosis.suggestions {
                println!("  try:      {s}");
            }
            if !diagnosis.suggestions.is_empty() {
                println!("            (JSON fragments go in a file given as --params FILE)");
            }
        }
        match &stop {
            Some(s) => println!("t_stop      {:.5} s ({})", s.t_stop_s, s.method),
            None => println!("t_stop      not found"),
        }
        match &features {
            Ok(f) => {
                let sd = |s: Option<f64>| s.map(|v| format!(" ± {v:.4}")).unwrap_or_default();
                let u = unc.as_ref();
                println!(
                    "Y_peak      {:.4} mm{}",
                    f.y_peak_mm,
                    sd(u.map(|u| u.y_peak_mm.std))
                );
                println!("t_peak      {:.4} s", f.t_peak_s);
                println!(
                    "t_1/2       {}{}",
                    opt(f.t_half_s),
                    sd(u.map(|u| u.t_half_s.std))
                );
                println!(
                    "t_1/4       {}{}",
                    opt(f.t_quarter_s),
                    sd(u.map(|u| u.t_quarter_s.std))
                );
                println!("settling    {}", opt(f.settling_time_s));
                match f.ringing {
                    Some(r) => println!(
                        "ringing     {:.2} Hz, ζ = {:.3}",
                        r.freq_hz, r.damping_ratio
                    ),
                    None => println!("ringing     none"),
                }
            }
            Err(e) => println!("features    not computed: {e}"),
        }
        if let Some(g) = &globe {
            println!(
                "globe       from P1 ({:+.4} mm/°): {} after the stop; lens-only Y_peak {}",
                g.slopes.p1_mm_per_deg,
                g.peak_after_deg
                    .map_or("—".into(), |p| format!("≤ {p:.3}°")),
                match &lens_features {
                    Some(Ok(f)) => format!("{:.4} mm", f.y_peak_mm),
                    _ => "—".into(),
                }
            );
        }
        if let Some(r) = &repeat_stats {
            println!(
                "over {} recordings: Y_peak {:.4} ± {:.4} mm, t_1/2 {:.4} ± {:.4} s, t_1/4 {:.4} ± {:.4} s",
                r.y_peak_mm.n,
                r.y_peak_mm.mean,
                r.y_peak_mm.std,
                r.t_half_s.mean,
                r.t_half_s.std,
                r.t_quarter_s.mean,
                r.t_quarter_s.std
            );
        }
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4} s")).unwrap_or_else(|| "—".into())
}

fn write_csv(
    path: &PathBuf,
    dets: &[FrameDetection],
    traces: &RecordedTraces,
    t_ref: Option<f64>,
    globe: Option<&GlobeSeparation>,
) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(
        w,
        "frame,t_s,t_from_stop_s,dx_mm,sigma_dx_mm,p1_x_mm,p1_y_mm,p4_x_mm,p4_y_mm,n_p1,n_p4,confidence,status,globe_deg,dx_lens_mm"
    )?;
    // NaN (not measured) is an empty field.
    let o = |v: f64| {
        if v.is_finite() {
            format!("{v:.6}")
        } else {
            String::new()
        }
    };
    for (k, d) in dets.iter().enumerate() {
        let t = traces.dx.t_s[k];
        let status = match &d.rejection {
            None => "ok",
            Some(Rejection::ReadError(_)) => "read_error",
            Some(Rejection::NoRing) => "no_ring",
            Some(Rejection::NoP4) => "no_p4",
            Some(Rejection::PoorFit { .. }) => "poor_fit",
        };
        writeln!(
            w,
            "{},{:.7},{},{},{},{},{},{},{},{},{},{:.4},{},{},{}",
            d.index,
            t,
            t_ref.map_or(String::new(), |r| o(t - r)),
            o(traces.dx.value_mm[k]),
            o(traces.sigma_dx_mm[k]),
            o(traces.p1_x.value_mm[k]),
            o(traces.p1_y_mm[k]),
            o(traces.p4_x_mm[k]),
            o(traces.p4_y_mm[k]),
            d.p1.as_ref().map_or(0, |r| r.spots.len()),
            d.p4.as_ref().map_or(0, |r| r.spots.len()),
            traces.confidence[k],
            status,
            globe.map_or(String::new(), |g| o(g.globe_deg[k])),
            globe.map_or(String::new(), |g| o(g.dx_lens_mm[k]))
        )?;
    }
    w.flush()?;
    Ok(())
}
