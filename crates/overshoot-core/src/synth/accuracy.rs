//! Accuracy of the imaging analysis on frames of the physically traced
//! renderer ([`crate::optics::render`]), with the renderer's exact truth.
//!
//! The twin of [`crate::imaging::accuracy`] (which uses the imaging crate's
//! own test renderer): here every frame is a crop of the scene's camera with
//! all four Purkinje images of every LED (P2/P3 clutter included), spot shapes
//! from the traced bundles, the sensor's background, shot and read noise and
//! 8-bit quantisation. Each frame has its own random pose, uniform in
//! tilt ±3°, decentration ±0.5 mm and globe ±1°, held over the exposure
//! unless the case moves the lens during it (motion blur).
//!
//! Truth: the Δx of the circles through the exposure-mean spot centres of P1
//! and P4 (what an unbiased detector converges to), in pixels. The error is
//! `detector Δx − truth Δx`; rows report RMS, bias and the largest error over
//! the accepted frames, and how many were accepted (the rest are marked by
//! the detector, not guessed), and the RMS x error of single P1 and P4 spots
//! against the renderer's exposure-mean spot centres.

use super::SynthError;
use crate::imaging::accuracy::{AccuracyRow, spot_x_errors};
use crate::imaging::{DetectParams, Frame as ImagingFrame, detect_frame};
use crate::optics::render::raster::Frame;
use crate::optics::render::{PoseHistory, Renderer};
use crate::optics::{EyePose, PurkinjeImage};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::scene::quantity::Quantity;
use rayon::prelude::*;

/// One case of the study: departures from the scene's nominal rendering.
#[derive(Clone, Debug, PartialEq)]
pub struct OpticsCase {
    pub label: String,
    /// Read noise, electrons RMS (`None` = the scene's).
    pub read_noise_electrons: Option<f64>,
    /// LEDs switched off (at random per frame; the same LEDs in P1 and P4).
    pub missing_leds: usize,
    /// Focus plane shifted deeper than the scene's, mm (defocus blur).
    pub focus_shift_mm: f64,
    /// Lens decentration change over the exposure, mm (motion blur).
    pub motion_dec_mm: f64,
}

impl OpticsCase {
    pub fn nominal(label: &str) -> OpticsCase {
        OpticsCase {
            label: label.into(),
            read_noise_electrons: None,
            missing_leds: 0,
            focus_shift_mm: 0.0,
            motion_dec_mm: 0.0,
        }
    }
}

/// Crop of the camera used by the study, px: holds P1–P4 of every pose drawn.
pub const STUDY_CROP_PX: (u32, u32) = (320, 256);

/// A renderer for `case` on a `crop` of the scene's camera, with `missing` LEDs removed.
fn case_renderer(
    scene: &Scene,
    case: &OpticsCase,
    crop: (u32, u32),
    seed: u64,
    missing: &[usize],
) -> Result<Renderer, SynthError> {
    let mut s = scene.clone();
    s.camera.width_px = crop.0;
    s.camera.height_px = crop.1;
    s.render.noise_seed = seed;
    if let Some(e) = case.read_noise_electrons {
        s.render.read_noise_electrons = e;
    }
    if case.focus_shift_mm != 0.0 {
        let depth_mm = s.render.focus_depth.si() * 1e3 + case.focus_shift_mm;
        s.render.focus_depth = Quantity::new(depth_mm, "mm")
            .ok_or_else(|| SynthError::BadSetting(format!("focus depth {depth_mm} mm")))?;
    }
    let mut r = Renderer::new(&s)?;
    let mut keep = 0;
    r.rx.leds_m.retain(|_| {
        keep += 1;
        !missing.contains(&(keep - 1))
    });
    Ok(r)
}

/// One analysed frame: `Some((Δx error px, confidence))` if accepted, and the
/// x errors [px] of the P1 and P4 spots matched to their true centres.
type FrameResult = (Option<(f64, f64)>, Vec<f64>, Vec<f64>);

/// Render and analyse one frame.
fn one_frame(
    scene: &Scene,
    case: &OpticsCase,
    crop: (u32, u32),
    seed: u64,
    k: usize,
    params: &DetectParams,
) -> Result<FrameResult, SynthError> {
    let mut rng = Rng::new(seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let pose = EyePose::from_deg_mm(
        rng.range(-3.0, 3.0),
        rng.range(-0.5, 0.5),
        rng.range(-1.0, 1.0),
    );
    let n_leds = scene.optics.illuminator.led_count as usize;
    let mut missing = Vec::new();
    while missing.len() < case.missing_leds.min(n_leds) {
        let m = rng.below(n_leds);
        if !missing.contains(&m) {
            missing.push(m);
        }
    }
    let renderer = case_renderer(scene, case, crop, seed, &missing)?;
    let mut end = pose;
    end.lens.decentration_m += case.motion_dec_mm * 1e-3;
    let history = PoseHistory::new(vec![0.0, renderer.exposure_s], vec![pose, end])
        .map_err(|e| SynthError::BadMotion(e.to_string()))?;
    let mut frame = Frame::new(renderer.width, renderer.height);
    // Frame k's exposure starts at 0 (its noise is seeded by k).
    let t0 = -(k as f64) / renderer.frame_rate_hz;
    let truth = renderer.render_frame(&history, k, t0, &mut frame);
    let bits = renderer.params.png_bit_depth;
    let mut levels = Vec::new();
    Renderer::quantize(&frame, bits, &mut levels);
    let (w, h) = (renderer.width as u32, renderer.height as u32);
    let image = if bits == 8 {
        ImagingFrame::from_u8(k, w, h, levels.iter().map(|&v| v as u8).collect())
    } else {
        ImagingFrame::from_u16(k, w, h, bits as u8, levels)
    }
    .map_err(|e| SynthError::Render {
        what: "frame",
        message: e.to_string(),
    })?;
    let circle = |i: PurkinjeImage| truth.circles.iter().find(|c| c.image == i);
    let (Some(c1), Some(c4)) = (circle(PurkinjeImage::P1), circle(PurkinjeImage::P4)) else {
        return Err(SynthError::Render {
            what: "renderer",
            message: format!("frame {k}: fewer than 3 spots of P1 or P4 traced at {pose:?}"),
        });
    };
    let d = detect_frame(&image, params, true);
    let centres = |i: PurkinjeImage| -> Vec<(f64, f64)> {
        truth
            .spots
            .iter()
            .filter(|s| s.image == i)
            .map(|s| (s.x_px, s.y_px))
            .collect()
    };
    Ok((
        d.dx_px.map(|dx| (dx - (c4.x_px - c1.x_px), d.confidence)),
        spot_x_errors(&d.spots, &centres(PurkinjeImage::P1)),
        spot_x_errors(&d.spots, &centres(PurkinjeImage::P4)),
    ))
}

/// Run one case over `frames` frames.
pub fn run_optics_case(
    scene: &Scene,
    case: &OpticsCase,
    frames: usize,
    seed: u64,
    crop: (u32, u32),
) -> Result<AccuracyRow, SynthError> {
    let params = DetectParams::default();
    let results: Vec<FrameResult> = (0..frames)
        .into_par_iter()
        .map(|k| one_frame(scene, case, crop, seed, k, &params))
        .collect::<Result<_, _>>()?;
    let renderer = case_renderer(scene, case, crop, seed, &[])?;
    let mm_per_px = renderer.pixel_m * 1e3;
    let ok: Vec<(f64, f64)> = results.iter().filter_map(|r| r.0).collect();
    let p1: Vec<f64> = results.iter().flat_map(|r| r.1.iter().copied()).collect();
    let p4: Vec<f64> = results.iter().flat_map(|r| r.2.iter().copied()).collect();
    Ok(AccuracyRow::from_errors(&case.label, frames, &ok, mm_per_px).with_spot_errors(&p1, &p4))
}

/// The standard sweeps on optics-renderer frames: (title, rows), `frames` per case.
pub fn optics_sweeps(
    scene: &Scene,
    frames: usize,
    seed: u64,
) -> Result<Vec<(String, Vec<AccuracyRow>)>, SynthError> {
    let crop = STUDY_CROP_PX;
    let full_scale_dn = f64::from((1u32 << scene.render.png_bit_depth) - 1);
    let dn = |e: f64| e / scene.render.full_well_electrons * full_scale_dn;
    let mut out = Vec::new();
    let run = |case: OpticsCase| run_optics_case(scene, &case, frames, seed, crop);

    let mut rows = Vec::new();
    let nominal = scene.render.read_noise_electrons;
    for e in [0.0, nominal, 50.0, 100.0, 200.0, 400.0] {
        let mut c = OpticsCase::nominal(&format!("read noise {e} e- ({:.2} DN)", dn(e)));
        c.read_noise_electrons = Some(e);
        rows.push(run(c)?);
    }
    out.push((
        format!(
            "noise (nominal: {nominal} e- read noise + shot noise, background {} of full scale)",
            scene.render.background
        ),
        rows,
    ));

    let mut rows = Vec::new();
    for missing in [0, 1, 2, 3] {
        let mut c = OpticsCase::nominal(&format!("{missing} of 7 LEDs off"));
        c.missing_leds = missing;
        rows.push(run(c)?);
    }
    out.push(("LED loss".to_string(), rows));

    let mut rows = Vec::new();
    for shift in [0.0, 1.0, 2.0, 4.0] {
        let mut c = OpticsCase::nominal(&format!("defocus: focus {shift} mm deeper"));
        c.focus_shift_mm = shift;
        rows.push(run(c)?);
    }
    for dec in [0.02, 0.05, 0.1] {
        let mut c = OpticsCase::nominal(&format!("motion blur: {dec} mm lens shift in exposure"));
        c.motion_dec_mm = dec;
        rows.push(run(c)?);
    }
    out.push(("blur".to_string(), rows));
    Ok(out)
}
