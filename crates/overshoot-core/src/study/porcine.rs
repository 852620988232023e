//! The porcine run summarised beside the study's Table 2.
//!
//! From the lens pose history of a run: the signed extremes of the
//! decentration (mm) and tilt (deg) with their times, and the study's eq. 4
//! proxy `Δx_P4−P1 = −0.000112 + 0.01977·tilt − 1.097·dec` (mm) reduced to
//! the overshoot features of Table 2 (Y_peak, t½, t¼) by
//! [`signal::compute_features`](crate::signal::compute_features) with the
//! default feature parameters (baseline: median of the last 50 ms; peak
//! searched from 10 ms before to 150 ms after the stop) and `t_stop` = the
//! end of the rotation profile. Times of features are relative to `t_stop`.

use serde::Serialize;

use crate::fsi::output::LensPose;
use crate::signal::{FeatureParams, Features, Trace, compute_features};

/// Table 2 of the study (P4 − P1 overshoot): `(Y_peak mm, t½ s, t¼ s)`.
pub const PAPER_TABLE2_SIMULATION: (f64, f64, f64) = (-0.2477, 0.018, 0.0248);
/// Table 2 of the study, experiment: `(Y_peak mm, t½ s, t¼ s)`.
pub const PAPER_TABLE2_EXPERIMENT: (f64, f64, f64) = (-0.2621, 0.0158, 0.0252);

/// The slopes of the study's eq. 4: mm of Δx per degree of tilt and per
/// mm of decentration.
pub const EQ4_DX_PER_TILT_DEG_MM: f64 = 0.01977;
pub const EQ4_DX_PER_DEC_MM_MM: f64 = -1.097;

/// The study's eq. 4 (mm) from tilt (deg) and decentration (mm).
pub fn eq4_dx_p4_p1_mm(tilt_deg: f64, dec_mm: f64) -> f64 {
    -0.000112 + EQ4_DX_PER_TILT_DEG_MM * tilt_deg + EQ4_DX_PER_DEC_MM_MM * dec_mm
}

/// A signed extreme of a history.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Extreme {
    /// Value with the largest magnitude (sign kept).
    pub value: f64,
    /// Its time (s, absolute).
    pub t_s: f64,
}

fn extreme(pose: &[LensPose], f: impl Fn(&LensPose) -> f64) -> Extreme {
    pose.iter()
        .map(|p| Extreme {
            value: f(p),
            t_s: p.t_s,
        })
        .max_by(|a, b| a.value.abs().total_cmp(&b.value.abs()))
        .unwrap_or(Extreme {
            value: 0.0,
            t_s: 0.0,
        })
}

/// Peak pose values and the eq. 4 overshoot features of one run.
#[derive(Clone, Debug, Serialize)]
pub struct PorcineSummary {
    pub dec_mm: Extreme,
    pub tilt_deg: Extreme,
    pub eq4_mm: Extreme,
    /// End of the rotation (s).
    pub t_stop_s: f64,
    /// Table 2 features of the eq. 4 trace; `None` with the reason when the
    /// trace has no measurable overshoot (e.g. too short a run).
    pub eq4_features: Option<Features>,
    pub features_error: Option<String>,
}

/// Summarises a lens pose history; `t_stop_s` is the end of the rotation.
pub fn summarise(pose: &[LensPose], t_stop_s: f64) -> PorcineSummary {
    let t: Vec<f64> = pose.iter().map(|p| p.t_s).collect();
    let y: Vec<f64> = pose
        .iter()
        .map(|p| eq4_dx_p4_p1_mm(p.tilt_deg, p.dec_mm))
        .collect();
    let (eq4_features, features_error) = match Trace::new(t, y)
        .and_then(|tr| compute_features(&tr, Some(t_stop_s), &FeatureParams::default()))
    {
        Ok(f) => (Some(f), None),
        Err(e) => (None, Some(e.to_string())),
    };
    PorcineSummary {
        dec_mm: extreme(pose, |p| p.dec_mm),
        tilt_deg: extreme(pose, |p| p.tilt_deg),
        eq4_mm: extreme(pose, |p| eq4_dx_p4_p1_mm(p.tilt_deg, p.dec_mm)),
        t_stop_s,
        eq4_features,
        features_error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic overshoot (Gaussian dip of −0.25 mm, σ 7 ms, 5 ms after
    /// the stop) built from pure decentration: the summary recovers the
    /// peak through eq. 4 and the half width 2σ√(2 ln 2).
    #[test]
    fn synthetic_overshoot_is_recovered() {
        let (t_stop, sigma, depth) = (0.08, 0.007, -0.25);
        let pose: Vec<LensPose> = (0..=825)
            .map(|k| {
                let t = k as f64 * 4e-4;
                let dx = depth * (-(t - t_stop - 0.005).powi(2) / (2.0 * sigma * sigma)).exp();
                LensPose {
                    t_s: t,
                    dec_mm: -(dx + 0.000112) / 1.097,
                    axial_mm: 0.0,
                    tilt_deg: 0.0,
                }
            })
            .collect();
        let s = summarise(&pose, t_stop);
        let f = s.eq4_features.expect("features");
        assert!((f.y_peak_mm - depth).abs() < 2e-3, "{f:?}");
        let half = 2.0 * sigma * (2.0 * std::f64::consts::LN_2).sqrt();
        // smoothing (2.5 ms kernel) widens the pattern a little
        assert!((f.t_half_s.unwrap() / half - 1.0).abs() < 0.05, "{f:?}");
        // the sampled extreme (0.4 ms grid, the dip sits between samples)
        assert!((s.eq4_mm.value - depth).abs() < 1e-3, "{:?}", s.eq4_mm);
        assert!(
            (s.eq4_mm.t_s - (t_stop + 0.005)).abs() <= 2e-4 + 1e-12,
            "{:?}",
            s.eq4_mm
        );
        assert!((f.t_peak_s - 0.005).abs() < 2e-4, "{f:?}");
    }
}
