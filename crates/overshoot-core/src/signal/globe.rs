//! The globe's own motion, read from the recording's P1 track, and the
//! P4 − P1 trace with it taken out.
//!
//! P1 (the front corneal reflection) moves with the globe's orientation
//! only; P4 moves with globe and lens together. For small globe angles
//! `g` both move linearly: `x_P1 = x_P1,rest + s₁ g` and
//! `Δx_P4−P1 = Δx_lens + s_Δ g`, with the slopes `s₁`, `s_Δ` (mm per
//! degree) from the optics of the eye (`optics::globe_sensitivity`; for the
//! default scene s₁ ≈ −0.0756 mm/°). So
//!
//! ```text
//! g(t)         = (x_P1(t) − x_P1,rest) / s₁
//! Δx_lens(t)   = Δx(t) − s_Δ · g(t)
//! ```
//!
//! with `x_P1,rest` the median P1 position over the last `rest_window_s` of
//! the recording (the globe at rest on its target). This separates a stage
//! that overshoots or rings from the lens's own overshoot, from the
//! recording alone. The image x axis must point along the optics' +x at the
//! eye (true of the app's renderer and of a camera looking along the eye's
//! axis without a mirror); pass `-s₁` otherwise.

use serde::Serialize;

use super::error::{Result, SignalError};
use super::trace::Trace;

/// Slopes of the eye's optics with the globe angle (mm per degree).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GlobeSlopes {
    pub p1_mm_per_deg: f64,
    pub dx_mm_per_deg: f64,
}

/// The globe track and the corrected trace.
#[derive(Clone, Debug, Serialize)]
pub struct GlobeSeparation {
    /// Globe angle relative to its rest orientation (deg), per sample; NaN
    /// where P1 is missing.
    pub globe_deg: Vec<f64>,
    /// `Δx − s_Δ g` (mm) per sample; NaN where either is missing.
    pub dx_lens_mm: Vec<f64>,
    /// P1 at rest (mm, image coordinates at the eye).
    pub p1_rest_mm: f64,
    pub slopes: GlobeSlopes,
    /// Largest |g| at or after `t_from_s` (deg): the globe's residual
    /// motion after the stop.
    pub peak_after_deg: Option<f64>,
}

/// Separates globe and lens motion (see the module doc). `p1_x` and `dx`
/// share their times; `peak_after_s` is where the residual globe motion is
/// measured from (e.g. the stop).
pub fn separate_globe(
    p1_x: &Trace,
    dx: &Trace,
    slopes: GlobeSlopes,
    rest_window_s: f64,
    peak_after_s: Option<f64>,
) -> Result<GlobeSeparation> {
    if p1_x.t_s != dx.t_s {
        return Err(SignalError::LengthMismatch {
            what: "P1 track vs Δx trace times",
            a: p1_x.len(),
            b: dx.len(),
        });
    }
    let usable = |v: f64, min: f64| v.is_finite() && v.abs() > min;
    if !usable(slopes.p1_mm_per_deg, 1e-9) || !slopes.dx_mm_per_deg.is_finite() {
        return Err(SignalError::InvalidParameter {
            field: "p1_mm_per_deg",
            message: format!(
                "{} mm/°: P1 must move with the globe to read its angle",
                slopes.p1_mm_per_deg
            ),
        });
    }
    if !(rest_window_s.is_finite() && rest_window_s > 0.0) {
        return Err(SignalError::InvalidParameter {
            field: "rest_window_s",
            message: format!("{rest_window_s} s: must be > 0"),
        });
    }
    let t_end = p1_x.t_s.last().copied().unwrap_or(0.0);
    let mut rest: Vec<f64> = p1_x
        .t_s
        .iter()
        .zip(&p1_x.value_mm)
        .filter(|(t, v)| **t >= t_end - rest_window_s && v.is_finite())
        .map(|(_, v)| *v)
        .collect();
    if rest.len() < 3 {
        return Err(SignalError::TooFewSamples {
            what: "P1 at rest (last samples of the recording)",
            have: rest.len(),
            need: 3,
        });
    }
    rest.sort_by(f64::total_cmp);
    let p1_rest_mm = rest[rest.len() / 2];
    let globe_deg: Vec<f64> = p1_x
        .value_mm
        .iter()
        .map(|x| (x - p1_rest_mm) / slopes.p1_mm_per_deg)
        .collect();
    let dx_lens_mm = dx
        .value_mm
        .iter()
        .zip(&globe_deg)
        .map(|(d, g)| d - slopes.dx_mm_per_deg * g)
        .collect();
    let peak_after_deg = peak_after_s.map(|t0| {
        p1_x.t_s
            .iter()
            .zip(&globe_deg)
            .filter(|(t, g)| **t >= t0 && g.is_finite())
            .fold(0.0_f64, |m, (_, g)| m.max(g.abs()))
    });
    Ok(GlobeSeparation {
        globe_deg,
        dx_lens_mm,
        p1_rest_mm,
        slopes,
        peak_after_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SLOPES: GlobeSlopes = GlobeSlopes {
        p1_mm_per_deg: -0.0756,
        dx_mm_per_deg: 0.004,
    };

    /// A ringing stage (25 Hz, 0.3°) plus a lens overshoot: the globe angle
    /// and the lens-only trace come back exactly.
    #[test]
    fn a_ringing_stage_is_separated_from_the_lens() {
        let fps = 640.0;
        let t: Vec<f64> = (0..200).map(|k| k as f64 / fps).collect();
        let globe =
            |t: f64| 0.3 * (2.0 * std::f64::consts::PI * 25.0 * t).sin() * (-t / 0.015).exp();
        let lens = |t: f64| -0.25 * (-((t - 0.01) / 0.007).powi(2)).exp();
        let p1: Vec<f64> = t
            .iter()
            .map(|&t| 2.55 + SLOPES.p1_mm_per_deg * globe(t))
            .collect();
        let mut dx: Vec<f64> = t
            .iter()
            .map(|&t| 0.1 + lens(t) + SLOPES.dx_mm_per_deg * globe(t))
            .collect();
        dx[17] = f64::NAN; // a rejected frame stays missing
        let p1 = Trace::new(t.clone(), p1).unwrap();
        let dx = Trace::new(t.clone(), dx).unwrap();
        let s = separate_globe(&p1, &dx, SLOPES, 0.05, Some(0.0)).unwrap();
        assert!((s.p1_rest_mm - 2.55).abs() < 1e-9);
        for (k, &tk) in t.iter().enumerate() {
            assert!((s.globe_deg[k] - globe(tk)).abs() < 1e-9, "{k}");
            if k != 17 {
                assert!((s.dx_lens_mm[k] - (0.1 + lens(tk))).abs() < 1e-9, "{k}");
            }
        }
        assert!(s.dx_lens_mm[17].is_nan());
        let peak = s.peak_after_deg.unwrap();
        let expected = t.iter().fold(0.0_f64, |m, &tk| m.max(globe(tk).abs()));
        assert!(
            (peak - expected).abs() < 1e-9 && peak > 0.1,
            "{peak} vs {expected}"
        );
    }

    #[test]
    fn bad_input_is_refused() {
        let t: Vec<f64> = (0..10).map(|k| k as f64 * 0.01).collect();
        let a = Trace::new(t.clone(), vec![1.0; 10]).unwrap();
        let b = Trace::new(t[..9].to_vec(), vec![0.0; 9]).unwrap();
        assert!(separate_globe(&a, &b, SLOPES, 0.05, None).is_err());
        let flat = GlobeSlopes {
            p1_mm_per_deg: 0.0,
            dx_mm_per_deg: 0.0,
        };
        assert!(separate_globe(&a, &a, flat, 0.05, None).is_err());
        let missing = Trace::new(t.clone(), vec![f64::NAN; 10]).unwrap();
        assert!(separate_globe(&missing, &a, SLOPES, 0.05, None).is_err());
    }
}
