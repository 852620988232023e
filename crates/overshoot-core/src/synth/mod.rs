//! # Synthetic experiments
//!
//! A complete recording made by the model, with its ground truth kept apart:
//!
//! ```text
//! scene ─(effects)─► FSI solver ─► lens pose + globe angle (Motion)
//!       ─► optics renderer (exposure blur, sensor noise) ─► gain, dropped frames
//!       ─► DIR/recording/frame_NNNNN.png + overshoot-video.json  (what imaging reads)
//!       ─► DIR/truth/truth.json, clean_trace.csv, frames.csv     (what the analysis must recover)
//! ```
//!
//! * [`motion`] — the FSI run (coarse mesh by default) with the model effects
//!   (`zonule_modulus_scale`, `stage_overshoot_deg`), or any given [`Motion`].
//! * [`recording`] — frames at the camera's rate from shortly before the stop
//!   through the settling (see its doc for the two clocks and the window).
//! * [`effects`] — the registry of named, switchable effects.
//! * [`truth`] — what is written to `truth/`.
//! * [`accuracy`] — the imaging detector's Δx error on optics-renderer frames
//!   (`overshoot-cli bench video-accuracy --renderer optics`).
//!
//! The clean trace is the exact-traced Δx_P4−P1 of every motion sample in the
//! recorded window (circle fits through the traced spot centres, as the
//! camera's analysis does), beside the scene's eq. 4 plane and its error.
//! Every random choice derives from one seed; no wall-clock time is written,
//! so the same seed and inputs give byte-identical files.

pub mod accuracy;
pub mod effects;
pub mod motion;
pub mod recording;
pub mod truth;

pub use effects::{EFFECTS, EffectSpec, Effects};
pub use motion::{Motion, MotionSettings, solve_motion};
pub use recording::{FrameRecord, RecordingSettings, RecordingTruth, write_recording};
pub use truth::TruthSummary;

use crate::optics::{Prescription, SolverParams, scene_plane, trace_run};
use crate::progress::Progress;
use crate::scene::Scene;
use std::path::Path;
use thiserror::Error;

/// Why a synthetic experiment could not be made.
#[derive(Debug, Error)]
pub enum SynthError {
    #[error("synth: unknown effect `{name}`; known effects: {known}")]
    UnknownEffect { name: String, known: String },
    #[error("synth: effect {name} = {value} is out of range {min}…{max} {unit}")]
    EffectOutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
        unit: &'static str,
    },
    #[error("synth: cannot read effect `{0}`: expected NAME=VALUE with a number, e.g. gain=1.5")]
    BadEffectSyntax(String),
    #[error(
        "synth: the scene's rotation is a measured CSV; synthetic runs need the trapezoidal profile (its stop time defines the recording)"
    )]
    MeasuredRotation,
    #[error(
        "synth: nothing to record: the motion ends at {end_s} s, not after the stop at {t_stop_s} s (plus one exposure)"
    )]
    NothingToRecord { end_s: f64, t_stop_s: f64 },
    #[error("synth: bad motion history: {0}")]
    BadMotion(String),
    #[error("synth: {0}")]
    BadSetting(String),
    #[error("synth: model: {0}")]
    Model(#[from] crate::model::ModelError),
    #[error("synth: optics: {0}")]
    Optics(#[from] crate::optics::OpticsError),
    #[error("synth: {what}: {message}")]
    Render { what: &'static str, message: String },
    #[error("synth: cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("synth: cancelled")]
    Cancelled,
}

/// What [`write_experiment`] produced.
#[derive(Clone, Debug)]
pub struct Experiment {
    pub truth: TruthSummary,
    pub recording: RecordingTruth,
}

/// Render `motion` into `out/recording/` and write its truth into `out/truth/`.
pub fn write_experiment(
    scene: &Scene,
    motion: &Motion,
    effects: &Effects,
    settings: &RecordingSettings,
    out: &Path,
    progress: &Progress,
) -> Result<Experiment, SynthError> {
    let description = format!(
        "Made by overshoot synth from scene `{}`, seed {}, motion: {}; effects: {}. Truth in ../truth/.{}",
        scene.name,
        settings.seed,
        motion.source,
        effects
            .values()
            .iter()
            .map(|(n, v)| format!("{n}={v}"))
            .collect::<Vec<_>>()
            .join(", "),
        settings
            .command
            .as_ref()
            .map_or(String::new(), |c| format!(" Command: {c}"))
    );
    let recording = write_recording(
        scene,
        motion,
        effects,
        settings,
        &description,
        &out.join("recording"),
        progress,
    )?;
    // The clean trace over the recorded window (earlier poses face away from the camera).
    let rx = Prescription::from_scene(scene)?;
    let params = SolverParams::default();
    let plane = scene_plane(&rx, &params)?;
    let window_from = motion.t_stop_s - settings.lead_s - recording.stop_offset_s - 0.002;
    let keep: Vec<usize> = (0..motion.times_s.len())
        .filter(|&i| motion.times_s[i] >= window_from)
        .collect();
    let times: Vec<f64> = keep.iter().map(|&i| motion.times_s[i]).collect();
    let poses: Vec<_> = keep.iter().map(|&i| motion.pose(i)).collect();
    let trace = trace_run(&rx, &times, &poses, &plane, &params)?;
    let (clean_features, clean_features_error) =
        match truth::clean_features(&trace, recording.stop_offset_s, motion.t_stop_s) {
            Ok(f) => (Some(f), None),
            Err(e) => (None, Some(e)),
        };
    let summary = TruthSummary {
        synthetic: true,
        scene_name: scene.name.clone(),
        seed: settings.seed,
        effects: effects.clone(),
        motion_source: motion.source.clone(),
        command: settings.command.clone(),
        t_stop_motion_s: motion.t_stop_s,
        t_stop_camera_s: motion.t_stop_s + recording.stop_offset_s,
        stop_offset_s: recording.stop_offset_s,
        frame_rate_hz: recording.frame_rate_hz,
        exposure_s: recording.exposure_s,
        width_px: recording.width_px,
        height_px: recording.height_px,
        bit_depth: recording.bit_depth,
        pixel_at_eye_um: recording.pixel_at_eye_um,
        start_time_s: recording.start_time_s,
        frames: recording.frames.len(),
        dropped_frames: recording.dropped_frames.clone(),
        plane_c0_mm: trace.plane_c0_mm,
        plane_c_tilt_mm_per_deg: trace.plane_c_tilt_mm_per_deg,
        plane_c_dec: trace.plane_c_dec,
        plane_error_max_mm: trace.plane_error.max_abs_mm,
        plane_error_rms_mm: trace.plane_error.rms_mm,
        clean_features,
        clean_features_error,
    };
    truth::write_truth(&out.join("truth"), &summary, &trace, &recording)?;
    Ok(Experiment {
        truth: summary,
        recording,
    })
}

/// The whole experiment: FSI solve with the effects, then [`write_experiment`].
pub fn run_synth(
    scene: &Scene,
    scene_dir: Option<&Path>,
    effects: &Effects,
    motion_settings: &MotionSettings,
    settings: &RecordingSettings,
    out: &Path,
    progress: &Progress,
) -> Result<(Motion, Experiment), SynthError> {
    let motion = solve_motion(scene, scene_dir, effects, motion_settings, progress)?;
    let experiment = write_experiment(scene, &motion, effects, settings, out, progress)?;
    Ok((motion, experiment))
}
