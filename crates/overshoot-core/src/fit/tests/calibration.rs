//! Damped sinusoid with known noise: recovery, and calibration of the 95 %
//! profile intervals over many seeded noise realisations.

use super::problems::{DampedSine, noisy_target, std_dev, times};
use crate::fit::{FitOptions, ParamSpec, fit};
use crate::progress::Progress;

const TRUTH: [f64; 4] = DampedSine::TRUTH;
const SIGMA: f64 = 0.05;

fn specs() -> Vec<ParamSpec> {
    DampedSine::specs()
}

#[test]
fn damped_sine_is_recovered_from_the_box_centre() {
    let t = times(200, 0.4);
    let target = noisy_target(&t, |t| DampedSine::value(&TRUTH, t), SIGMA, 1);
    let rep = fit(
        &DampedSine { t },
        &target,
        &specs(),
        &FitOptions::default(),
        &Progress::none(),
    )
    .unwrap();
    assert!(rep.stop_reason.converged(), "{:?}", rep.stop_reason);
    for (key, truth) in ["amp", "zeta", "omega", "phi"].iter().zip(TRUTH) {
        let p = &rep.params[*key];
        assert!(
            (p.value - truth).abs() < 4.0 * p.stderr,
            "{key}: {} ± {} vs {truth}",
            p.value,
            p.stderr
        );
        assert!(p.stderr < 0.1 * truth.abs(), "{key} stderr {}", p.stderr);
        assert!(p.identifiability > 0.99, "{key}: {}", p.identifiability);
    }
    assert!(
        (rep.chi2_red - 1.0).abs() < 4.0 * (2.0 / rep.dof as f64).sqrt(),
        "χ²_red {}",
        rep.chi2_red
    );
    assert!(rep.warnings.is_empty(), "{:?}", rep.warning_messages());
}

#[test]
fn profile_intervals_cover_the_truth_95_percent_of_the_time() {
    const REALISATIONS: usize = 80;
    let t = times(200, 0.4);
    let options = FitOptions {
        global: None,
        ..FitOptions::default()
    };
    let mut covered = [0usize; 4];
    let mut covered_wald = [0usize; 4];
    let mut estimates = vec![Vec::new(); 4];
    let mut half_widths = vec![Vec::new(); 4];
    for seed in 0..REALISATIONS as u64 {
        let target = noisy_target(&t, |t| DampedSine::value(&TRUTH, t), SIGMA, 1000 + seed);
        // Start 2 % off the truth: this test is about the intervals, not the search.
        let params = DampedSine::specs_started_at_truth_times(1.02);
        let rep = fit(
            &DampedSine { t: t.clone() },
            &target,
            &params,
            &options,
            &Progress::none(),
        )
        .unwrap();
        assert!(
            rep.stop_reason.converged(),
            "seed {seed}: {:?}",
            rep.stop_reason
        );
        for (k, key) in ["amp", "zeta", "omega", "phi"].iter().enumerate() {
            let p = &rep.params[*key];
            assert!(
                p.ci95[0] < p.value && p.value < p.ci95[1],
                "seed {seed} {key}: {:?} {}",
                p.ci95,
                p.value
            );
            covered[k] += usize::from((p.ci95[0]..=p.ci95[1]).contains(&TRUTH[k]));
            covered_wald[k] += usize::from((p.ci95_wald[0]..=p.ci95_wald[1]).contains(&TRUTH[k]));
            estimates[k].push(p.value);
            half_widths[k].push(0.5 * (p.ci95[1] - p.ci95[0]));
        }
    }
    // Binomial(80, 0.95): P(X ≤ 70) = 0.65 %, so ≥ 71 covered per parameter.
    for k in 0..4 {
        assert!(
            covered[k] >= 71,
            "parameter {k}: profile covered {}/{REALISATIONS}",
            covered[k]
        );
        assert!(
            covered_wald[k] >= 71,
            "parameter {k}: Wald covered {}/{REALISATIONS}",
            covered_wald[k]
        );
        // Not trivially wide: the mean half-width ≈ 1.96 × the spread of the estimates.
        let mean_half = half_widths[k].iter().sum::<f64>() / REALISATIONS as f64;
        let ratio = mean_half / (1.96 * std_dev(&estimates[k]));
        assert!(
            (0.75..1.33).contains(&ratio),
            "parameter {k}: half-width / (1.96 sd) = {ratio}"
        );
    }
    let pooled: usize = covered.iter().sum();
    assert!(
        pooled <= (0.99 * 4.0 * REALISATIONS as f64) as usize,
        "pooled coverage {pooled}/{} too high",
        4 * REALISATIONS
    );
}
