//! Per-frame Purkinje detection: spots → rings → deblended members (the
//! rings refitted when a member moved, [`super::deblend`]) → P1, P4
//! centres, Δx and a confidence, or a reason why the frame is rejected.
//!
//! Confidence ∈ [0, 1] = c_count · c_fit, with
//! c_count = min(n₁, n₄)/n_leds (capped at 1) and
//! c_fit = 1 / (1 + (σ_Δx / `sigma_ref_px`)²), σ_Δx = √(σ²ₓ,P1 + σ²ₓ,P4) the
//! standard error of Δx from the two circle fits. A frame is rejected (never
//! guessed) when either ring is missing or σ_Δx > `max_sigma_dx_px`.
//!
//! Units: pixels; convert with [`super::Calibration::mm_per_px`].

use super::deblend::{DeblendParams, deblend_ring};
use super::frame::Frame;
use super::rings::{RingFit, RingParams, find_rings, refit};
use super::spots::{Spot, SpotParams, find_spots};
use serde::{Deserialize, Serialize};

/// All parameters of the detector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DetectParams {
    pub spots: SpotParams,
    pub rings: RingParams,
    /// Deblending of ring members merged with a foreign spot.
    pub deblend: DeblendParams,
    /// Scale of σ_Δx at which the fit confidence halves [px]. Default 0.05.
    pub sigma_ref_px: f64,
    /// Largest σ_Δx accepted [px]. Default 0.5.
    pub max_sigma_dx_px: f64,
}

impl Default for DetectParams {
    fn default() -> Self {
        DetectParams {
            spots: SpotParams::default(),
            rings: RingParams::default(),
            deblend: DeblendParams::default(),
            sigma_ref_px: 0.05,
            max_sigma_dx_px: 0.5,
        }
    }
}

/// Why a frame gives no Δx.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "detail", rename_all = "snake_case")]
pub enum Rejection {
    /// The frame could not be read (message names frame and byte).
    ReadError(String),
    /// No ring of at least `min_spots` spots was found.
    NoRing,
    /// P1 was found but no ring qualifies as P4.
    NoP4,
    /// The fit uncertainty is above the limit.
    PoorFit { sigma_dx_px: f64 },
}

/// Detection result of one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameDetection {
    pub index: usize,
    pub p1: Option<RingFit>,
    pub p4: Option<RingFit>,
    /// P4 − P1 horizontal distance [px], if accepted.
    pub dx_px: Option<f64>,
    /// Standard error of Δx [px].
    pub sigma_dx_px: Option<f64>,
    pub confidence: f64,
    pub rejection: Option<Rejection>,
    /// Spots found (kept only when asked, e.g. for overlays).
    pub spots: Vec<Spot>,
    pub n_spots: usize,
    pub noise_dn: f64,
}

impl FrameDetection {
    /// A frame that could not be read.
    pub fn read_error(index: usize, message: String) -> Self {
        FrameDetection {
            index,
            p1: None,
            p4: None,
            dx_px: None,
            sigma_dx_px: None,
            confidence: 0.0,
            rejection: Some(Rejection::ReadError(message)),
            spots: Vec::new(),
            n_spots: 0,
            noise_dn: f64::NAN,
        }
    }
}

/// Detect P1 and P4 in one frame.
pub fn detect_frame(frame: &Frame, p: &DetectParams, keep_spots: bool) -> FrameDetection {
    let (mut spots, stats) = find_spots(frame, &p.spots);
    let mut rings = find_rings(&spots, &p.rings);
    if p.deblend.enabled {
        for ring in [&mut rings.p1, &mut rings.p4].into_iter().flatten() {
            if deblend_ring(frame, &mut spots, ring, stats.noise_dn, &p.deblend)
                && let Some(r) = refit(&spots, ring)
            {
                *ring = r;
            }
        }
    }
    let mut d = FrameDetection {
        index: frame.index,
        p1: rings.p1,
        p4: rings.p4,
        dx_px: None,
        sigma_dx_px: None,
        confidence: 0.0,
        rejection: None,
        n_spots: spots.len(),
        spots: if keep_spots { spots } else { Vec::new() },
        noise_dn: stats.noise_dn,
    };
    match (&d.p1, &d.p4) {
        (None, _) => d.rejection = Some(Rejection::NoRing),
        (Some(_), None) => d.rejection = Some(Rejection::NoP4),
        (Some(a), Some(b)) => {
            let s = (a.sigma_x_px.powi(2) + b.sigma_x_px.powi(2)).sqrt();
            // With exactly 3 dof-free points σ is NaN: treat as unknown → reject.
            let s = if s.is_finite() { s } else { f64::INFINITY };
            if s > p.max_sigma_dx_px {
                d.rejection = Some(Rejection::PoorFit { sigma_dx_px: s });
            } else {
                let n = a.spots.len().min(b.spots.len()) as f64;
                let c_count = (n / p.rings.n_leds as f64).min(1.0);
                let c_fit = 1.0 / (1.0 + (s / p.sigma_ref_px).powi(2));
                d.confidence = c_count * c_fit;
                d.dx_px = Some(b.center_x_px - a.center_x_px);
                d.sigma_dx_px = Some(s);
            }
        }
    }
    d
}
