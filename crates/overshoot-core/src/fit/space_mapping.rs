//! Output space mapping: the fast model corrected by the full FE model's
//! motion at the last point where both were run.
//!
//! The fast parametric model follows the full model to ≈ 0.2 % of the
//! camera history, but a recording resolves far less: a systematic 0.2 %
//! across a whole trace of 150+ frames is several standard errors of a
//! weakly identified parameter (the damping's C_min), and it appears in no
//! interval. Output space mapping (Bandler et al., IEEE MTT 52, 2004;
//! Koziel, Bandler & Madsen, IEEE MTT 54, 2006) removes it to first order
//! at the cost of a few full runs:
//!
//! ```text
//! d_k(τ)     = m_full(x_k)(τ) − m_fast(x_k)(τ)        motion defect at x_k
//! m_k(x)(τ)  = m_fast(x)(τ) + d_k(τ)                  corrected fast model
//! x_{k+1}    = argmin_x  χ²(y, optics(m_k(x)))
//! ```
//!
//! `m` is the lens motion (decentration, tilt, globe angle) on the stop
//! axis τ = t − t_stop, so the stop-offset nuisance and the exposure
//! average act on the corrected motion as on any other. The corrected
//! model equals the full model at `x_k` and has the fast model's
//! derivatives; at the fixed point the fit's normal equations hold with
//! the full model's residual, which is what a full-model fit would solve
//! up to the (small) difference of the two Jacobians.

use serde::Serialize;

use super::report::FitReport;
use crate::model::Motion;

/// Full minus fast motion on the stop axis (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct MotionDefect {
    /// τ = t − t_stop of each sample (s), increasing.
    tau_s: Vec<f64>,
    dec_mm: Vec<f64>,
    tilt_deg: Vec<f64>,
    globe_deg: Vec<f64>,
}

impl MotionDefect {
    /// `full − fast`, sampled at the fast motion's times (the full
    /// motion interpolated linearly at the same τ; clamped at its ends).
    pub fn between(full: &Motion, fast: &Motion) -> Self {
        let n = fast.times_s.len();
        let mut defect = MotionDefect {
            tau_s: Vec::with_capacity(n),
            dec_mm: Vec::with_capacity(n),
            tilt_deg: Vec::with_capacity(n),
            globe_deg: Vec::with_capacity(n),
        };
        let full_tau: Vec<f64> = full.times_s.iter().map(|t| t - full.t_stop_s).collect();
        for i in 0..n {
            let tau = fast.times_s[i] - fast.t_stop_s;
            defect.tau_s.push(tau);
            defect
                .dec_mm
                .push(interpolate(&full_tau, &full.dec_mm, tau) - fast.dec_mm[i]);
            defect
                .tilt_deg
                .push(interpolate(&full_tau, &full.tilt_deg, tau) - fast.tilt_deg[i]);
            defect
                .globe_deg
                .push(interpolate(&full_tau, &full.globe_deg, tau) - fast.globe_deg[i]);
        }
        defect
    }

    /// `motion + defect` (the defect interpolated at the motion's τ).
    pub fn apply(&self, motion: &Motion) -> Motion {
        let mut out = motion.clone();
        for i in 0..out.times_s.len() {
            let tau = out.times_s[i] - out.t_stop_s;
            out.dec_mm[i] += interpolate(&self.tau_s, &self.dec_mm, tau);
            out.tilt_deg[i] += interpolate(&self.tau_s, &self.tilt_deg, tau);
            out.globe_deg[i] += interpolate(&self.tau_s, &self.globe_deg, tau);
        }
        out.source = format!("{} + full-model defect", motion.source);
        out
    }

    /// The largest |defect| of decentration (mm) and tilt (°).
    pub fn peak(&self) -> (f64, f64) {
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        (max_abs(&self.dec_mm), max_abs(&self.tilt_deg))
    }
}

/// Linear interpolation of `(xs, ys)` at `x`, clamped to the end values.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 0 {
        return 0.0;
    }
    let k = xs.partition_point(|&s| s < x);
    if k == 0 {
        return ys[0];
    }
    if k >= n {
        return ys[n - 1];
    }
    let (x0, x1) = (xs[k - 1], xs[k]);
    let a = (x - x0) / (x1 - x0);
    ys[k - 1] * (1.0 - a) + ys[k] * a
}

/// One step of the mapping, as the report shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpaceMappingStep {
    /// The fit's values (SI, the fit's order) this step ended at.
    pub x_si: Vec<f64>,
    /// The largest move of a parameter in this step, in its standard
    /// errors ([`shift_scales`]: the larger of the fast fit's Wald and
    /// profile ones).
    pub max_shift_stderr: f64,
    /// The corrected model's camera-sampled deviation from the full model
    /// at the step's new point (the defect of the previous point applied):
    /// what the correction leaves.
    /// `None` for the last step when it converged (no full run there).
    pub corrected_deviation: Option<f64>,
}

/// The mapping's record in `fit.json` (`full_model_check.space_mapping`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpaceMapping {
    pub steps: Vec<SpaceMappingStep>,
    /// Full FE runs the mapping made (the closing check's included).
    pub full_runs: usize,
    /// Whether the last step moved less than [`CONVERGED_SHIFT_STDERR`].
    pub converged: bool,
    /// Largest |defect| at the last full run: decentration (mm), tilt (°).
    pub last_defect_dec_mm: f64,
    pub last_defect_tilt_deg: f64,
}

/// Each parameter's unit of movement for the mapping's convergence test:
/// the larger of its standard error and its profile interval's half-width
/// over 1.96, from the fast model's fit (with profiles). The Jacobian's
/// standard error alone collapses where two parameters trade off (rank
/// lost): measured on a 405 kPa full-chain recording, C_min's was
/// 0.0014 Pa·s against a profile interval of [1.8, 6.1] Pa·s, so a move of
/// 0.44 Pa·s counted as 313 "standard errors" and the mapping spent its
/// full runs without converging. NaN where neither is known (such a
/// parameter never counts as settled).
pub fn shift_scales(report: &FitReport, keys: &[String]) -> Vec<f64> {
    keys.iter()
        .map(|k| {
            let Some(p) = report.param(k) else {
                return f64::NAN;
            };
            let half = 0.5 * (p.ci95[1] - p.ci95[0]) / 1.96;
            match (p.stderr.is_finite(), half.is_finite() && half > 0.0) {
                (true, true) => p.stderr.max(half),
                (true, false) => p.stderr,
                (false, true) => half,
                (false, false) => f64::NAN,
            }
        })
        .collect()
}

/// A step that moves every parameter by less than this many of its
/// [`shift_scales`] ends the mapping.
pub const CONVERGED_SHIFT_STDERR: f64 = 0.1;
/// Full runs the mapping may make, the closing check's included.
pub const MAX_FULL_RUNS: usize = 3;

#[cfg(test)]
mod tests {
    use super::*;

    fn motion(t_stop_s: f64, f: impl Fn(f64) -> f64, dt: f64) -> Motion {
        let times_s: Vec<f64> = (0..=200).map(|k| k as f64 * dt).collect();
        Motion {
            dec_mm: times_s.iter().map(|&t| f(t - t_stop_s)).collect(),
            tilt_deg: times_s.iter().map(|&t| 10.0 * f(t - t_stop_s)).collect(),
            globe_deg: times_s.iter().map(|&t| -f(t - t_stop_s)).collect(),
            times_s,
            t_stop_s,
            source: "test".into(),
        }
    }

    #[test]
    fn the_corrected_fast_motion_equals_the_full_one_where_the_defect_was_taken() {
        let fast = motion(0.05, |tau| (40.0 * tau).sin(), 1e-3);
        // full: another shape on a finer grid, same stop
        let full = motion(0.05, |tau| 1.1 * (40.0 * tau).sin() + 0.01 * tau, 0.5e-3);
        let d = MotionDefect::between(&full, &fast);
        let corrected = d.apply(&fast);
        for i in 0..corrected.times_s.len() {
            let tau = corrected.times_s[i] - 0.05;
            if tau > 0.1 - 0.05 {
                break; // the full motion ends at 0.1 s
            }
            let want = 1.1 * (40.0 * tau).sin() + 0.01 * tau;
            // the full motion interpolated on its grid: second order in dt
            assert!(
                (corrected.dec_mm[i] - want).abs() < 2e-4,
                "τ {tau}: {} vs {want}",
                corrected.dec_mm[i]
            );
            assert!((corrected.tilt_deg[i] - 10.0 * want).abs() < 2e-3);
            assert!((corrected.globe_deg[i] + want).abs() < 2e-4);
        }
        let (dec, tilt) = d.peak();
        assert!(dec > 0.09 && tilt > 0.9, "{dec} {tilt}");
    }

    #[test]
    fn the_defect_follows_the_stop_axis_when_the_stop_moves() {
        // the same defect applied to a motion whose stop is 3 ms later
        let fast = motion(0.05, |tau| tau, 1e-3);
        let full = motion(0.05, |tau| tau + 0.2 * (tau > 0.0) as i32 as f64, 1e-3);
        let d = MotionDefect::between(&full, &fast);
        let later = motion(0.053, |tau| tau, 1e-3);
        let c = d.apply(&later);
        for i in 0..c.times_s.len() {
            let tau = c.times_s[i] - 0.053;
            let step = if tau > 1.5e-3 {
                0.2
            } else if tau < -1.5e-3 {
                0.0
            } else {
                continue; // the interpolated jump
            };
            assert!((c.dec_mm[i] - tau - step).abs() < 1e-9, "τ {tau}");
        }
    }
}
