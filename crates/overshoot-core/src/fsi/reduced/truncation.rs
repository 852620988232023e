//! The second stage's dimension chosen by the outputs it must reproduce.
//!
//! A proper orthogonal decomposition orders directions by the energy of
//! the training snapshots; an energy tolerance then says how many to keep.
//! That count is a poor proxy for what a fit needs: on the porcine box a
//! tolerance of 1e-10 keeps 217 of 416 dimensions (0.29 % off the full
//! model, 0.5–0.9 s per evaluation) and 1e-6 keeps 34 (18 ms) but is
//! 2.1 % off at one point. The lens pose is a handful of linear outputs of
//! a state whose energy is mostly in the humors, so the dimension the
//! outputs need is not the one the energy needs.
//!
//! Here the dimension is measured instead: the first-stage model's lens
//! pose histories at the training points **and at validation points the
//! decomposition never saw** are the references; a candidate dimension
//! `r` (the leading `r` directions) is accepted when its largest output
//! deviation over all of them is within the tolerance. The smallest
//! accepted `r` up to the energy tolerance's count is found by a ladder
//! and a bisection; every candidate tried is reported
//! ([`TruncationStep`]), so the choice can be checked.
//!
//! The deviation ([`output_deviation`]) is the largest absolute
//! difference over all output steps, relative to the reference's largest
//! magnitude, of the decentration, the tilt and (optionally) one linear
//! combination of the two (the camera's Δx is nearly linear in both, and
//! the two can cancel in it, so the combination is checked on its own).

use nalgebra::DMatrix;

use super::super::output::LensPose;

/// One candidate dimension tried, and its worst output deviation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TruncationStep {
    pub dimension: usize,
    /// Largest relative deviation over every training and validation point.
    pub worst_deviation: f64,
}

/// The channels the deviation compares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputChannels {
    /// Weights `(per mm of decentration, per degree of tilt)` of a linear
    /// combination compared beside the two (e.g. the camera's Δx plane).
    pub combination: Option<(f64, f64)>,
}

/// Largest relative deviation of `run` from `reference` (same output
/// steps) over decentration, tilt and the optional combination; `None`
/// when the histories do not line up (different lengths or times) or a
/// value is not finite.
pub fn output_deviation(
    run: &[LensPose],
    reference: &[LensPose],
    channels: OutputChannels,
) -> Option<f64> {
    if run.len() != reference.len() || run.is_empty() {
        return None;
    }
    // each channel as weights (per mm of decentration, per degree of tilt)
    let mut quantities = vec![(1.0, 0.0), (0.0, 1.0)];
    if let Some(w) = channels.combination {
        quantities.push(w);
    }
    let mut worst = 0.0f64;
    for &(w_dec, w_tilt) in &quantities {
        let q = |p: &LensPose| w_dec * p.dec_mm + w_tilt * p.tilt_deg;
        let (mut scale, mut diff) = (0.0f64, 0.0f64);
        for (a, b) in run.iter().zip(reference) {
            if (a.t_s - b.t_s).abs() > 1e-9 * b.t_s.abs().max(1.0) {
                return None;
            }
            let (ya, yb) = (q(a), q(b));
            if !(ya.is_finite() && yb.is_finite()) {
                return None;
            }
            scale = scale.max(yb.abs());
            diff = diff.max((ya - yb).abs());
        }
        if scale > 0.0 {
            worst = worst.max(diff / scale);
        } else if diff > 0.0 {
            return Some(f64::INFINITY);
        }
    }
    Some(worst)
}

/// The smallest `r ≤ max_r` with `worst(r) ≤ tolerance`, searched by a
/// ladder from `start` (×1.5 each rung) and a bisection between the last
/// rung that failed and the first that passed; `max_r` itself is taken
/// when no rung passes (and reported as it measured). `worst` returns the
/// candidate's worst deviation (infinite when it could not run).
pub fn smallest_dimension(
    start: usize,
    max_r: usize,
    tolerance: f64,
    worst: &mut dyn FnMut(usize) -> f64,
) -> (usize, Vec<TruncationStep>) {
    let mut steps = Vec::new();
    let mut try_r = |r: usize, steps: &mut Vec<TruncationStep>| {
        let w = worst(r);
        steps.push(TruncationStep {
            dimension: r,
            worst_deviation: w,
        });
        w <= tolerance
    };
    let max_r = max_r.max(1);
    let mut failed = 0usize;
    let mut r = start.clamp(1, max_r);
    let passed = loop {
        if try_r(r, &mut steps) {
            break r;
        }
        failed = r;
        if r == max_r {
            return (max_r, steps);
        }
        r = (((r as f64) * 1.5).ceil() as usize).max(r + 1).min(max_r);
    };
    // bisection in (failed, passed]
    let (mut lo, mut hi) = (failed, passed);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if try_r(mid, &mut steps) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (hi, steps)
}

/// The leading `r` columns of `w`.
pub fn leading_columns(w: &DMatrix<f64>, r: usize) -> DMatrix<f64> {
    w.columns(0, r.min(w.ncols())).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(t: f64, dec: f64, tilt: f64) -> LensPose {
        LensPose {
            t_s: t,
            dec_mm: dec,
            axial_mm: 0.0,
            tilt_deg: tilt,
        }
    }

    #[test]
    fn deviation_is_relative_to_the_reference_peak_per_channel() {
        let reference = vec![pose(0.0, 0.0, 0.0), pose(1.0, 2.0, 10.0)];
        let run = vec![pose(0.0, 0.01, 0.0), pose(1.0, 2.0, 10.2)];
        let d = output_deviation(&run, &reference, OutputChannels { combination: None }).unwrap();
        // dec 0.01/2 = 0.5 %, tilt 0.2/10 = 2 %
        assert!((d - 0.02).abs() < 1e-12, "{d}");
    }

    #[test]
    fn the_combination_catches_a_cancelling_error() {
        // dec and tilt each 1 % off, but their combination nearly cancels
        // in the reference, so its relative error is large
        let reference = vec![pose(0.0, 1.0, 1.0), pose(1.0, 1.0, 1.0)];
        let run = vec![pose(0.0, 1.01, 0.99), pose(1.0, 1.01, 0.99)];
        let none = output_deviation(&run, &reference, OutputChannels { combination: None });
        let comb = output_deviation(
            &run,
            &reference,
            OutputChannels {
                combination: Some((1.0, -0.9)),
            },
        );
        assert!((none.unwrap() - 0.01).abs() < 1e-12);
        // |0.01 + 0.009| / 0.1 = 19 %
        assert!((comb.unwrap() - 0.19).abs() < 1e-9, "{comb:?}");
    }

    #[test]
    fn misaligned_or_non_finite_histories_give_none() {
        let reference = vec![pose(0.0, 1.0, 1.0), pose(1.0, 1.0, 1.0)];
        let shifted = vec![pose(0.0, 1.0, 1.0), pose(1.1, 1.0, 1.0)];
        let nan = vec![pose(0.0, 1.0, 1.0), pose(1.0, f64::NAN, 1.0)];
        let c = OutputChannels { combination: None };
        assert_eq!(output_deviation(&shifted, &reference, c), None);
        assert_eq!(output_deviation(&nan, &reference, c), None);
        assert_eq!(output_deviation(&reference[..1], &reference, c), None);
    }

    #[test]
    fn search_finds_the_smallest_passing_dimension_and_reports_each_try() {
        // deviation falls as 1/r: ≤ 0.01 from r = 100
        let mut calls = Vec::new();
        let (r, steps) = smallest_dimension(8, 400, 0.01, &mut |r| {
            calls.push(r);
            1.0 / r as f64
        });
        assert_eq!(r, 100);
        assert_eq!(steps.len(), calls.len());
        assert!(
            steps
                .iter()
                .any(|s| s.dimension == 99 && s.worst_deviation > 0.01)
        );
        assert!(steps.iter().all(|s| s.dimension <= 400));
        // far fewer tries than a scan
        assert!(calls.len() < 20, "{calls:?}");
    }

    #[test]
    fn search_takes_the_cap_when_nothing_passes() {
        let (r, steps) = smallest_dimension(8, 50, 1e-3, &mut |_| 1.0);
        assert_eq!(r, 50);
        assert_eq!(steps.last().unwrap().dimension, 50);
        // a failing candidate (infinite) is reported, not hidden
        let (r, _) =
            smallest_dimension(4, 6, 0.1, &mut |r| if r < 6 { f64::INFINITY } else { 0.0 });
        assert_eq!(r, 6);
    }
}
