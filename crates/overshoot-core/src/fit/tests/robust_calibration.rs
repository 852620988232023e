//! Calibration of the robust (Huber) fit's intervals when the stated σ is
//! wrong and the noise has heavier tails than a Gaussian — what a detector
//! gives (its per-frame σ was 1.2–1.6× too small on the full chain's
//! recordings, BENCHMARKS.md).

use super::problems::{DampedSine, std_dev, times};
use crate::fit::{FitOptions, Target, fit};
use crate::progress::Progress;
use crate::rng::Rng;

const TRUTH: [f64; 4] = DampedSine::TRUTH;
const STATED_SIGMA: f64 = 0.05;

/// Noise of `scale × STATED_SIGMA`: Gaussian, or with probability
/// `contamination` from a 4× wider Gaussian.
fn target(t: &[f64], scale: f64, contamination: f64, seed: u64) -> Target {
    let mut rng = Rng::new(seed);
    let y: Vec<f64> = t
        .iter()
        .map(|&t| {
            let wide = rng.uniform() < contamination;
            let s = scale * STATED_SIGMA * if wide { 4.0 } else { 1.0 };
            DampedSine::value(&TRUTH, t) + s * rng.normal()
        })
        .collect();
    Target::trace(t, &y, &vec![STATED_SIGMA; t.len()]).unwrap()
}

/// Coverage of the profile and Wald intervals per parameter, and the mean
/// half-width over 1.96 × the estimates' spread.
fn coverage(scale: f64, contamination: f64, realisations: usize) -> Vec<(usize, usize, f64)> {
    let t = times(100, 0.4);
    let options = FitOptions {
        global: None,
        ..FitOptions::for_recording()
    };
    let mut out = vec![(0, 0, 0.0); 4];
    let mut estimates = vec![Vec::new(); 4];
    let mut half = [0.0; 4];
    for seed in 0..realisations as u64 {
        let data = target(&t, scale, contamination, 5000 + seed);
        let params = DampedSine::specs_started_at_truth_times(1.02);
        let rep = fit(
            &DampedSine { t: t.clone() },
            &data,
            &params,
            &options,
            &Progress::none(),
        )
        .unwrap();
        for (k, key) in DampedSine::KEYS.iter().enumerate() {
            let p = &rep.params[*key];
            out[k].0 += usize::from((p.ci95[0]..=p.ci95[1]).contains(&TRUTH[k]));
            out[k].1 += usize::from((p.ci95_wald[0]..=p.ci95_wald[1]).contains(&TRUTH[k]));
            estimates[k].push(p.value);
            half[k] += 0.5 * (p.ci95[1] - p.ci95[0]) / realisations as f64;
        }
    }
    for k in 0..4 {
        out[k].2 = half[k] / (1.96 * std_dev(&estimates[k]));
    }
    out
}

/// Measured 2026-12-21 (80 realisations each, profile intervals):
/// covered 74–77/80 with the stated σ right or 1.55× too small (half-width
/// / 1.96 sd 1.01–1.06), 76–79/80 with 10 % of samples 4× wider
/// (1.16–1.25: conservative). So the Huber fit's χ²_red scaling and
/// sandwich carry a wrong σ and heavy tails into honest intervals; the
/// full chain's shortfall is elsewhere (BENCHMARKS.md, session 18).
#[test]
fn robust_intervals_stay_calibrated_when_sigma_is_understated_and_tails_are_heavy() {
    for (scale, contamination) in [(1.55, 0.0), (1.55, 0.1)] {
        let c = coverage(scale, contamination, 80);
        for (k, &(profile, wald, width)) in c.iter().enumerate() {
            // Binomial(80, 0.95): P(X ≤ 70) = 0.65 %
            assert!(
                profile >= 71,
                "σ × {scale}, {contamination}: parameter {k} profile {profile}/80"
            );
            assert!(
                wald >= 71,
                "σ × {scale}, {contamination}: parameter {k} Wald {wald}/80"
            );
            assert!(
                (0.75..1.5).contains(&width),
                "σ × {scale}, {contamination}: parameter {k} half-width / 1.96 sd = {width}"
            );
        }
    }
}
