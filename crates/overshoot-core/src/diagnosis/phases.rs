//! **Where**: the phases of a run on the stop axis, and the residual split
//! by phase with a significance test per phase.
//!
//! Phases (τ = t − t_stop): acceleration, cruise and deceleration from the
//! commanded rotation profile's kinks; after the stop, from the fitted
//! (noise-free) model trace: **overshoot** from the stop to the first
//! return through the settled level, **ringing** until the last excursion
//! beyond 10 % of the peak, **settled** after it. The settled level is the
//! median of the last fifth of the trace.
//!
//! Per phase with `n ≥ 3` samples: the RMS residual (µm), `χ² = Σ (r/σ)²`
//! with the diagnosis's noise-scaled σ, the standardised excess
//! `z = (χ² − n)/√(2n)` and `p = P(χ²(n) ≥ χ²)`; significant when
//! `p < 0.01 / (number of phases)` (Bonferroni).

use serde::Serialize;

use crate::fit::quantile::chi2_cdf;
use crate::fsi::rotation::RotationProfile;

/// A phase of the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Acceleration,
    Cruise,
    Deceleration,
    Overshoot,
    Ringing,
    Settled,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Acceleration => "acceleration",
            Phase::Cruise => "cruise",
            Phase::Deceleration => "deceleration",
            Phase::Overshoot => "overshoot",
            Phase::Ringing => "ringing",
            Phase::Settled => "settled",
        }
    }
}

/// A phase's span on the stop axis (s), `[from_s, to_s)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseSpan {
    pub phase: Phase,
    pub from_s: f64,
    pub to_s: f64,
}

/// The phases of a run: the commanded profile (its stop at `t_stop_s`) and
/// the model's trace on the stop axis (`tau_s`, `dx_mm`, finite values).
pub fn phases(
    commanded: &RotationProfile,
    t_stop_s: f64,
    tau_s: &[f64],
    dx_mm: &[f64],
) -> Vec<PhaseSpan> {
    let mut out = Vec::new();
    let kinks: Vec<f64> = commanded
        .kink_times()
        .iter()
        .map(|t| t - t_stop_s)
        .collect();
    if kinks.len() == 4 {
        for (phase, a, b) in [
            (Phase::Acceleration, kinks[0], kinks[1]),
            (Phase::Cruise, kinks[1], kinks[2]),
            (Phase::Deceleration, kinks[2], 0.0),
        ] {
            if b > a {
                out.push(PhaseSpan {
                    phase,
                    from_s: a,
                    to_s: b,
                });
            }
        }
    }
    let after: Vec<(f64, f64)> = tau_s
        .iter()
        .zip(dx_mm)
        .filter(|(t, y)| **t >= 0.0 && y.is_finite())
        .map(|(t, y)| (*t, *y))
        .collect();
    let end = after.last().map_or(0.0, |p| p.0);
    let (t_return, t_settle) = if after.len() >= 5 {
        let tail: Vec<f64> = after[after.len() * 4 / 5..].iter().map(|p| p.1).collect();
        let mut sorted = tail.clone();
        sorted.sort_by(f64::total_cmp);
        let level = sorted[sorted.len() / 2];
        let (i_peak, peak) = after
            .iter()
            .enumerate()
            .map(|(i, p)| (i, p.1 - level))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .expect("non-empty");
        let t_return = after[i_peak..]
            .iter()
            .find(|p| (p.1 - level) * peak.signum() < 0.0)
            .map_or(end, |p| p.0);
        let t_settle = after
            .iter()
            .rev()
            .find(|p| (p.1 - level).abs() > 0.1 * peak.abs())
            .map_or(t_return, |p| p.0)
            .max(t_return);
        (t_return, t_settle)
    } else {
        (end, end)
    };
    for (phase, a, b) in [
        (Phase::Overshoot, 0.0, t_return),
        (Phase::Ringing, t_return, t_settle),
        (Phase::Settled, t_settle, f64::INFINITY),
    ] {
        if b > a {
            out.push(PhaseSpan {
                phase,
                from_s: a,
                to_s: b,
            });
        }
    }
    out
}

/// The residual of one phase.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseResidual {
    pub phase: Phase,
    pub channel: &'static str,
    pub from_s: f64,
    pub to_s: f64,
    pub n: usize,
    pub rms_um: f64,
    pub chi2: f64,
    pub z: f64,
    pub p_value: f64,
    pub significant: bool,
}

/// The residual `data − model` (mm) with σ (mm, noise-scaled) split by
/// `spans` (see the module doc).
pub fn where_table(
    spans: &[PhaseSpan],
    tau_s: &[f64],
    residual_mm: &[f64],
    sigma_mm: &[f64],
    channel: &'static str,
) -> Vec<PhaseResidual> {
    let tested = spans.len().max(1) as f64;
    let mut out = Vec::new();
    for span in spans {
        let idx: Vec<usize> = (0..tau_s.len())
            .filter(|&i| {
                tau_s[i] >= span.from_s && tau_s[i] < span.to_s && residual_mm[i].is_finite()
            })
            .collect();
        let n = idx.len();
        if n < 3 {
            continue;
        }
        let rms_um =
            1e3 * (idx.iter().map(|&i| residual_mm[i].powi(2)).sum::<f64>() / n as f64).sqrt();
        let chi2: f64 = idx
            .iter()
            .map(|&i| (residual_mm[i] / sigma_mm[i]).powi(2))
            .sum();
        let nf = n as f64;
        let p_value = 1.0 - chi2_cdf(chi2, nf);
        out.push(PhaseResidual {
            phase: span.phase,
            channel,
            from_s: span.from_s,
            to_s: span.to_s,
            n,
            rms_um,
            chi2,
            z: (chi2 - nf) / (2.0 * nf).sqrt(),
            p_value,
            significant: p_value < 0.01 / tested,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped ringing after the stop: overshoot to the first return,
    /// ringing, then settled; the trapezoid's three phases before.
    #[test]
    fn phases_follow_the_profile_and_the_model_trace() {
        let profile = RotationProfile::default();
        let stop = profile.end_s();
        let tau: Vec<f64> = (0..400).map(|k| -0.01 + k as f64 * 1e-3 / 1.6).collect();
        let dx: Vec<f64> = tau
            .iter()
            .map(|&t| {
                if t < 0.0 {
                    0.0
                } else {
                    0.1 * (-t / 0.02).exp() * (2.0 * std::f64::consts::PI * 20.0 * t).cos()
                }
            })
            .collect();
        let p = phases(&profile, stop, &tau, &dx);
        let names: Vec<Phase> = p.iter().map(|s| s.phase).collect();
        assert_eq!(
            names,
            [
                Phase::Acceleration,
                Phase::Cruise,
                Phase::Deceleration,
                Phase::Overshoot,
                Phase::Ringing,
                Phase::Settled
            ]
        );
        // first return of a cos at 20 Hz: a quarter period
        let overshoot = p[3];
        assert!((overshoot.to_s - 0.0125).abs() < 1e-3, "{overshoot:?}");
        // 10 % of the peak: e^{−t/0.02} = 0.1 → t ≈ 46 ms (last excursion before)
        assert!(p[4].to_s > 0.03 && p[4].to_s < 0.047, "{:?}", p[4]);
        let decel = p[2];
        assert!((decel.from_s + 1700.0 / 60000.0).abs() < 1e-9);
    }

    #[test]
    fn the_where_table_flags_only_the_phase_with_a_misfit() {
        let spans = [
            PhaseSpan {
                phase: Phase::Overshoot,
                from_s: 0.0,
                to_s: 0.1,
            },
            PhaseSpan {
                phase: Phase::Settled,
                from_s: 0.1,
                to_s: 0.2,
            },
        ];
        let mut rng = crate::rng::Rng::new(5);
        let tau: Vec<f64> = (0..200).map(|k| k as f64 * 1e-3).collect();
        let r: Vec<f64> = tau
            .iter()
            .map(|&t| 1e-3 * rng.normal() + if t < 0.1 { 2e-3 } else { 0.0 })
            .collect();
        let w = where_table(&spans, &tau, &r, &vec![1e-3; 200], "dx");
        assert_eq!(w.len(), 2);
        assert!(w[0].significant && w[0].rms_um > 2.0, "{:?}", w[0]);
        assert!(!w[1].significant, "{:?}", w[1]);
    }
}
