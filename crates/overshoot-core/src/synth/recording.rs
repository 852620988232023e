//! Rendering the recording of a synthetic experiment: camera frames of the
//! Purkinje pattern for the motion, with the recording-level effects.
//!
//! Clocks: the **motion clock** is the solver's (t = 0 when the stage starts);
//! the **camera clock** is what the recording's sidecar states. Frame `k`'s
//! exposure starts at `t_start + k/fps` on the camera clock, where
//! `t_start = t_stop − lead` is the nominal start (`lead` = 10 ms by default:
//! the globe is then ≈ 3° from facing the camera and the pattern is in the
//! field, so the recording covers the last of the deceleration, the stop and
//! the settling, to the end of the run). With stop jitter δ the stop really
//! happens at `t_stop + δ` on the camera clock, i.e. frame `k` samples the
//! motion at `t_start − δ + k/fps`. The camera clock does not know δ; the
//! truth does.
//!
//! Per frame the optics renderer ([`crate::optics::render`]) traces P1–P4 of
//! every LED at `exposure_samples` poses over the exposure (motion blur), adds
//! background, shot and read noise seeded from the experiment's seed and the
//! frame index; then the sensor gain multiplies every level, the frame is
//! quantised to the scene's bit depth, and dropped frames are written black.

use super::SynthError;
use super::effects::Effects;
use super::motion::Motion;
use crate::imaging::folder::Sidecar;
use crate::optics::render::noise::SplitMix64;
use crate::optics::render::raster::Frame;
use crate::optics::render::{FrameTruth, PoseHistory, Renderer};
use crate::optics::{EyePose, PurkinjeImage};
use crate::progress::Progress;
use crate::scene::Scene;
use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use serde::Serialize;
use std::path::Path;

/// Settings of the recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordingSettings {
    /// Seed of every random choice (sensor noise, jitter, dropped frames).
    pub seed: u64,
    /// Nominal start of the recording before the stop, s. Default 0.01.
    pub lead_s: f64,
    /// Sensor window (width, height) in pixels around the camera axis; `None` = the scene's camera.
    pub crop_px: Option<(u32, u32)>,
    /// Most frames to write (`None` = to the end of the motion).
    pub max_frames: Option<usize>,
    /// The command that made the recording, written into the sidecar and the truth.
    pub command: Option<String>,
}

impl Default for RecordingSettings {
    fn default() -> Self {
        RecordingSettings {
            seed: 1,
            lead_s: 0.01,
            crop_px: None,
            max_frames: None,
            command: None,
        }
    }
}

/// What the truth says about one frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameRecord {
    pub index: usize,
    /// Exposure start on the camera clock, s.
    pub camera_time_s: f64,
    /// Mid-exposure on the motion clock, s.
    pub motion_mid_s: f64,
    pub dropped: bool,
    /// Δx of the mid-exposure pose (exact trace), mm.
    pub dx_mid_mm: Option<f64>,
    /// Δx of the circles through the exposure-mean spot centres (what an
    /// unbiased detector converges to), mm.
    pub dx_exposure_mm: Option<f64>,
    /// Exposure-mean circle centres in frame pixels (x right, y down).
    pub p1_px: Option<[f64; 2]>,
    pub p4_px: Option<[f64; 2]>,
}

/// The recording as written, and its truth.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordingTruth {
    pub frames: Vec<FrameRecord>,
    pub frame_rate_hz: f64,
    pub exposure_s: f64,
    pub width_px: usize,
    pub height_px: usize,
    pub bit_depth: u32,
    pub pixel_at_eye_um: f64,
    /// Nominal start (camera clock) = t_stop − lead, s.
    pub start_time_s: f64,
    /// Stop offset δ drawn from the jitter, s (motion t ↦ camera t + δ).
    pub stop_offset_s: f64,
    pub dropped_frames: Vec<usize>,
}

fn to_pose_history(m: &Motion) -> Result<PoseHistory, SynthError> {
    let poses: Vec<EyePose> = (0..m.times_s.len()).map(|i| m.pose(i)).collect();
    PoseHistory::new(m.times_s.clone(), poses).map_err(|e| SynthError::BadMotion(e.to_string()))
}

/// `count` distinct frame indices in `1..n`, chosen with `rng`, sorted.
fn pick_dropped(rng: &mut SplitMix64, n: usize, count: usize) -> Vec<usize> {
    let count = count.min(n.saturating_sub(1));
    let mut chosen = Vec::with_capacity(count);
    while chosen.len() < count {
        let k = 1 + (rng.next_u64() % (n as u64 - 1)) as usize;
        if !chosen.contains(&k) {
            chosen.push(k);
        }
    }
    chosen.sort_unstable();
    chosen
}

/// Uniform in [−1, 1) from one draw.
fn uniform_pm1(rng: &mut SplitMix64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Write an 8- or 16-bit grayscale PNG with the best (smallest) compression.
pub fn write_png_compact(
    path: &Path,
    width: usize,
    height: usize,
    bits: u32,
    pixels: &[u16],
) -> Result<(), SynthError> {
    let io = |e: &dyn std::fmt::Display| SynthError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let file = std::fs::File::create(path).map_err(|e| io(&e))?;
    let encoder = PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        CompressionType::Best,
        FilterType::Adaptive,
    );
    let (bytes, color): (Vec<u8>, _) = if bits == 8 {
        (
            pixels.iter().map(|&v| v as u8).collect(),
            image::ExtendedColorType::L8,
        )
    } else {
        (
            pixels.iter().flat_map(|v| v.to_ne_bytes()).collect(),
            image::ExtendedColorType::L16,
        )
    };
    encoder
        .write_image(&bytes, width as u32, height as u32, color)
        .map_err(|e| io(&e))
}

/// Render the recording of `motion` into `dir` (frames + sidecar).
pub fn write_recording(
    scene: &Scene,
    motion: &Motion,
    effects: &Effects,
    settings: &RecordingSettings,
    description: &str,
    dir: &Path,
    progress: &Progress,
) -> Result<RecordingTruth, SynthError> {
    motion.validate()?;
    if !(settings.lead_s.is_finite() && settings.lead_s >= 0.0) {
        return Err(SynthError::BadSetting(format!(
            "lead_s = {} must be a finite number ≥ 0",
            settings.lead_s
        )));
    }
    let mut scene = scene.clone();
    if let Some((w, h)) = settings.crop_px {
        if !(16..=16384).contains(&w) || !(16..=16384).contains(&h) {
            return Err(SynthError::BadSetting(format!(
                "crop {w}x{h}: width and height must be 16…16384 px"
            )));
        }
        scene.camera.width_px = w;
        scene.camera.height_px = h;
    }
    // Sensor noise seeded by the experiment's seed (frames are seeded by index inside).
    scene.render.noise_seed = settings.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x5EED;
    let renderer = Renderer::new(&scene)?;
    let history = to_pose_history(motion)?;
    let mut rng = SplitMix64::new(settings.seed ^ 0xA5A5_5A5A_0F0F_F0F0);
    let stop_offset_s = effects.stop_jitter_ms * 1e-3 * uniform_pm1(&mut rng);
    let fps = renderer.frame_rate_hz;
    let start_time_s = motion.t_stop_s - settings.lead_s;
    let motion_t0 = start_time_s - stop_offset_s;
    let t_end = *motion.times_s.last().expect("validated: ≥ 2 samples");
    let span = t_end - motion_t0 - renderer.exposure_s;
    if span < 0.0 {
        return Err(SynthError::NothingToRecord {
            end_s: t_end,
            t_stop_s: motion.t_stop_s,
        });
    }
    let mut count = (span * fps).floor() as usize + 1;
    if let Some(m) = settings.max_frames {
        count = count.min(m.max(1));
    }
    let dropped = pick_dropped(&mut rng, count, effects.dropped_frames);
    std::fs::create_dir_all(dir).map_err(|e| SynthError::Write {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let bits = renderer.params.png_bit_depth;
    let mut frame = Frame::new(renderer.width, renderer.height);
    let mut pixels = Vec::new();
    let gain = effects.gain as f32;
    let mut frames = Vec::with_capacity(count);
    for k in 0..count {
        progress.check().map_err(|_| SynthError::Cancelled)?;
        let truth: FrameTruth = renderer.render_frame(&history, k, motion_t0, &mut frame);
        let is_dropped = dropped.binary_search(&k).is_ok();
        if gain != 1.0 {
            frame.data.iter_mut().for_each(|v| *v *= gain);
        }
        Renderer::quantize(&frame, bits, &mut pixels);
        if is_dropped {
            pixels.fill(0);
        }
        write_png_compact(
            &dir.join(format!("frame_{k:05}.png")),
            renderer.width,
            renderer.height,
            bits,
            &pixels,
        )?;
        let circle = |image: PurkinjeImage| truth.circles.iter().find(|c| c.image == image);
        let (c1, c4) = (circle(PurkinjeImage::P1), circle(PurkinjeImage::P4));
        frames.push(FrameRecord {
            index: k,
            camera_time_s: start_time_s + k as f64 / fps,
            motion_mid_s: motion_t0 + k as f64 / fps + 0.5 * renderer.exposure_s,
            dropped: is_dropped,
            dx_mid_mm: truth.dx_mm,
            dx_exposure_mm: c1.zip(c4).map(|(a, b)| b.x_mm - a.x_mm),
            p1_px: c1.map(|c| [c.x_px, c.y_px]),
            p4_px: c4.map(|c| [c.x_px, c.y_px]),
        });
        progress.report((k + 1) as f64 / count as f64, "rendering frames");
    }
    let sidecar = Sidecar {
        fps: Some(fps),
        pixel_pitch_um: Some(renderer.rx.pixel_pitch_m * 1e6),
        magnification: Some(renderer.rx.magnification),
        start_time_s: Some(start_time_s),
        synthetic: true,
        description: Some(format!(
            "SYNTHETIC recording (not measured data). {description}"
        )),
    };
    sidecar.write_json(dir).map_err(|e| SynthError::Write {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(RecordingTruth {
        frames,
        frame_rate_hz: fps,
        exposure_s: renderer.exposure_s,
        width_px: renderer.width,
        height_px: renderer.height,
        bit_depth: bits,
        pixel_at_eye_um: renderer.pixel_m * 1e6,
        start_time_s,
        stop_offset_s,
        dropped_frames: dropped,
    })
}
