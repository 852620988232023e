//! Accuracy study of the detector on frames from [`super::testrender`] with
//! exact truth: RMS error of Δx = x_P4 − x_P1 versus noise, spot loss, blur,
//! spot shape and clutter.
//!
//! Each case renders `frames` frames with random sub-pixel placements (P1
//! centre uniform in ±15 px around the frame centre, P4 − P1 uniform in
//! ±20 px × ±5 px), optionally `missing_per_ring` random LEDs removed from
//! each ring, and reports over the accepted frames the RMS, bias and largest
//! error of Δx [px and µm at the eye], plus the rejected fraction, and the
//! RMS x error of single P1 and P4 spots against their true centres (every
//! true spot matched to the nearest detected spot within [`SPOT_MATCH_PX`],
//! accepted frames or not).

use super::detect::{DetectParams, detect_frame};
use super::rng::Rng;
use super::spots::Spot;
use super::testrender::{RenderSpec, SpotShape, Stray, render};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One line of an accuracy table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AccuracyRow {
    pub label: String,
    pub frames: usize,
    pub accepted: usize,
    pub rms_dx_px: f64,
    pub rms_dx_um: f64,
    pub bias_dx_px: f64,
    pub max_abs_dx_px: f64,
    pub mean_confidence: f64,
    /// RMS x error of single P1 spots [px] (None if none was matched).
    #[serde(default)]
    pub rms_p1_x_px: Option<f64>,
    /// RMS x error of single P4 spots [px].
    #[serde(default)]
    pub rms_p4_x_px: Option<f64>,
}

/// Largest distance between a true spot centre and the detected spot
/// matched to it [px].
pub const SPOT_MATCH_PX: f64 = 1.0;

/// x errors [px] of the detected spots nearest to each true centre (within
/// [`SPOT_MATCH_PX`]; unmatched true spots are skipped).
pub fn spot_x_errors(detected: &[Spot], truth_px: &[(f64, f64)]) -> Vec<f64> {
    truth_px
        .iter()
        .filter_map(|&(x, y)| {
            detected
                .iter()
                .map(|s| (s.x_px - x, (s.x_px - x).hypot(s.y_px - y)))
                .filter(|&(_, d)| d <= SPOT_MATCH_PX)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(ex, _)| ex)
        })
        .collect()
}

fn rms(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt())
}

impl AccuracyRow {
    /// The row of `frames` frames of which `ok` (Δx error px, confidence) were accepted.
    pub fn from_errors(label: &str, frames: usize, ok: &[(f64, f64)], mm_per_px: f64) -> Self {
        let n = ok.len().max(1) as f64;
        let rms = (ok.iter().map(|e| e.0 * e.0).sum::<f64>() / n).sqrt();
        AccuracyRow {
            label: label.to_string(),
            frames,
            accepted: ok.len(),
            rms_dx_px: if ok.is_empty() { f64::NAN } else { rms },
            rms_dx_um: if ok.is_empty() {
                f64::NAN
            } else {
                rms * mm_per_px * 1e3
            },
            bias_dx_px: ok.iter().map(|e| e.0).sum::<f64>() / n,
            max_abs_dx_px: ok.iter().map(|e| e.0.abs()).fold(0.0, f64::max),
            mean_confidence: ok.iter().map(|e| e.1).sum::<f64>() / n,
            rms_p1_x_px: None,
            rms_p4_x_px: None,
        }
    }

    /// The same row with the per-spot x errors [px] of P1 and P4.
    pub fn with_spot_errors(mut self, p1_x_px: &[f64], p4_x_px: &[f64]) -> Self {
        self.rms_p1_x_px = rms(p1_x_px);
        self.rms_p4_x_px = rms(p4_x_px);
        self
    }
}

/// A 420×420 crop of the nominal study frame (rings, P2, P3 and two strays
/// fit inside), the template of every case.
pub fn study_template() -> RenderSpec {
    let mut s = RenderSpec::nominal();
    s.width_px = 420;
    s.height_px = 420;
    s.place(210.3, 209.6, 11.8, 2.6);
    s.strays = vec![
        Stray {
            x_px: 40.0,
            y_px: 50.0,
            amplitude_dn: 220.0,
            sigma_px: 1.5,
        },
        Stray {
            x_px: 380.0,
            y_px: 370.0,
            amplitude_dn: 120.0,
            sigma_px: 3.0,
        },
    ];
    s
}

/// Frame `k` of a case: `template` with its own noise seed and a random
/// sub-pixel placement (P1 centre uniform in ±15 px around the frame
/// centre, P4 − P1 uniform in ±20 px × ±5 px), and the generator that drew
/// it (for further random choices of the frame).
pub fn random_placement(template: &RenderSpec, seed: u64, k: usize) -> (RenderSpec, Rng) {
    let mut rng = Rng::new(seed ^ (k as u64).wrapping_mul(0x9E37_79B9));
    let mut spec = template.clone();
    spec.seed = seed.wrapping_add(k as u64);
    let (cx, cy) = (spec.width_px as f64 / 2.0, spec.height_px as f64 / 2.0);
    spec.place(
        cx + rng.range(-15.0, 15.0),
        cy + rng.range(-15.0, 15.0),
        rng.range(-20.0, 20.0),
        rng.range(-5.0, 5.0),
    );
    (spec, rng)
}

/// Run one case.
pub fn run_case(
    label: &str,
    template: &RenderSpec,
    frames: usize,
    missing_per_ring: usize,
    seed: u64,
    params: &DetectParams,
    mm_per_px: f64,
) -> AccuracyRow {
    type FrameResult = (Option<(f64, f64)>, Vec<f64>, Vec<f64>);
    let results: Vec<FrameResult> = (0..frames)
        .into_par_iter()
        .map(|k| {
            let (mut spec, mut rng) = random_placement(template, seed, k);
            for ring in [&mut spec.p1, &mut spec.p4] {
                ring.missing.clear();
                while ring.missing.len() < missing_per_ring.min(ring.n_leds) {
                    let m = rng.below(ring.n_leds);
                    if !ring.missing.contains(&m) {
                        ring.missing.push(m);
                    }
                }
            }
            let (frame, truth) = render(&spec, k);
            let d = detect_frame(&frame, params, true);
            (
                d.dx_px.map(|dx| (dx - truth.dx_px, d.confidence)),
                spot_x_errors(&d.spots, &spec.p1.spot_centres()),
                spot_x_errors(&d.spots, &spec.p4.spot_centres()),
            )
        })
        .collect();
    let ok: Vec<(f64, f64)> = results.iter().filter_map(|r| r.0).collect();
    let p1: Vec<f64> = results.iter().flat_map(|r| r.1.iter().copied()).collect();
    let p4: Vec<f64> = results.iter().flat_map(|r| r.2.iter().copied()).collect();
    AccuracyRow::from_errors(label, frames, &ok, mm_per_px).with_spot_errors(&p1, &p4)
}

/// The standard sweeps: (title, rows). `frames` per case.
pub fn standard_sweeps(
    frames: usize,
    seed: u64,
    mm_per_px: f64,
) -> Vec<(String, Vec<AccuracyRow>)> {
    let p = DetectParams::default();
    let t = study_template();
    let mut out = Vec::new();

    let mut rows = Vec::new();
    for noise in [0.0, 1.0, 2.0, 4.0, 8.0, 12.0] {
        let mut s = t.clone();
        s.read_noise_dn = noise;
        rows.push(run_case(
            &format!("read noise {noise} DN"),
            &s,
            frames,
            0,
            seed,
            &p,
            mm_per_px,
        ));
    }
    out.push(("noise (nominal: 2 DN read + shot 0.05)".to_string(), rows));

    let mut rows = Vec::new();
    for missing in [0, 1, 2, 3] {
        rows.push(run_case(
            &format!("{missing} of 7 LEDs missing per ring"),
            &t,
            frames,
            missing,
            seed,
            &p,
            mm_per_px,
        ));
    }
    out.push(("spot loss".to_string(), rows));

    let mut rows = Vec::new();
    for blur in [0.0, 0.5, 1.0, 2.0, 3.0] {
        let mut s = t.clone();
        s.blur_sigma_px = blur;
        rows.push(run_case(
            &format!("blur σ {blur} px"),
            &s,
            frames,
            0,
            seed,
            &p,
            mm_per_px,
        ));
    }
    out.push(("blur".to_string(), rows));

    let mut rows = Vec::new();
    let shapes = [
        ("gaussian σ 1.2 px", SpotShape::Gaussian { sigma_px: 1.2 }),
        ("gaussian σ 4 px", SpotShape::Gaussian { sigma_px: 4.0 }),
        ("top-hat r 3 px", SpotShape::TopHat { radius_px: 3.0 }),
        (
            "annulus r 2–4 px",
            SpotShape::Annulus {
                r_inner_px: 2.0,
                r_outer_px: 4.0,
            },
        ),
    ];
    for (name, shape) in shapes {
        let mut s = t.clone();
        s.p1.shape = shape;
        s.p4.shape = shape;
        rows.push(run_case(name, &s, frames, 0, seed, &p, mm_per_px));
    }
    let mut s = t.clone();
    s.p1.amplitude_dn = 600.0;
    s.p4.amplitude_dn = 300.0;
    rows.push(run_case(
        "saturated (P1 600, P4 300 DN peaks, 8-bit)",
        &s,
        frames,
        0,
        seed,
        &p,
        mm_per_px,
    ));
    let mut s = t.clone();
    s.p2_factor = 0.0;
    s.p3_factor = 0.0;
    s.strays.clear();
    rows.push(run_case(
        "no clutter (no P2, P3, strays)",
        &s,
        frames,
        0,
        seed,
        &p,
        mm_per_px,
    ));
    let mut s = t.clone();
    s.p2_factor = 0.3;
    s.p3_factor = 0.3;
    rows.push(run_case(
        "strong clutter (P2, P3 at 0.3)",
        &s,
        frames,
        0,
        seed,
        &p,
        mm_per_px,
    ));
    out.push(("shape, saturation, clutter".to_string(), rows));
    out
}
