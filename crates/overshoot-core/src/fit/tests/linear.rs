//! Linear least squares: LM must land on the normal-equation solution, the
//! covariance must be `(XᵀWX)⁻¹` (unscaled) or `χ²_red (XᵀWX)⁻¹` (scaled), and
//! the profile interval of a quadratic χ² must equal the Wald interval.

use super::problems::times;
use crate::fit::{ClosureModel, FitOptions, ParamSpec, Target, UnitDimension, fit};
use crate::imaging::rng::Rng;
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector};

fn quadratic_data() -> (Vec<f64>, Target) {
    let t = times(40, 2.0);
    let mut rng = Rng::new(11);
    let sigma: Vec<f64> = t.iter().map(|t| 0.05 + 0.05 * t).collect();
    let y: Vec<f64> = t
        .iter()
        .zip(&sigma)
        .map(|(t, s)| 0.7 - 1.3 * t + 0.4 * t * t + s * rng.normal())
        .collect();
    let target = Target::trace(&t, &y, &sigma).unwrap();
    (t, target)
}

#[test]
fn linear_regression_is_exact_least_squares() {
    let (t, target) = quadratic_data();
    let params = ["c0=-10..10", "c1=-10..10", "c2=-10..10"].map(|s| ParamSpec::parse(s).unwrap());
    let model = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, t)| *o = x[0] + x[1] * t + x[2] * t * t);
        Ok(())
    });
    // Normal equations with W = diag(1/σ²).
    let xw = DMatrix::from_fn(t.len(), 3, |i, j| t[i].powi(j as i32) / target.sigma()[i]);
    let yw = DVector::from_fn(t.len(), |i, _| target.values()[i] / target.sigma()[i]);
    let normal_inv = (xw.transpose() * &xw).try_inverse().unwrap();
    let beta = &normal_inv * xw.transpose() * &yw;
    let chi2_exact = (&xw * &beta - &yw).norm_squared();

    for scaled in [false, true] {
        let options = FitOptions {
            global: None,
            scale_covariance: scaled,
            ..FitOptions::default()
        };
        let rep = fit(&model, &target, &params, &options, &Progress::none()).unwrap();
        assert!(rep.stop_reason.converged(), "{:?}", rep.stop_reason);
        let s2 = if scaled {
            chi2_exact / (t.len() - 3) as f64
        } else {
            1.0
        };
        assert!((rep.chi2 - chi2_exact).abs() < 1e-9 * chi2_exact);
        for (k, key) in ["c0", "c1", "c2"].iter().enumerate() {
            let p = &rep.params[*key];
            // LM stops within 1e-4 standard errors of the optimum (its
            // Gauss–Newton decrement test): well inside 1e-3 of them.
            assert!(
                (p.value - beta[k]).abs() < 1e-3 * p.stderr,
                "{key}: {} vs {}",
                p.value,
                beta[k]
            );
            for j in 0..3 {
                let expect = s2 * normal_inv[(k, j)];
                let scale = (normal_inv[(k, k)] * normal_inv[(j, j)]).sqrt() * s2;
                assert!(
                    (rep.covariance[k][j] - expect).abs() < 1e-7 * scale,
                    "C[{k}][{j}]"
                );
            }
            assert!((p.stderr - (s2 * normal_inv[(k, k)]).sqrt()).abs() < 1e-7 * p.stderr);
            // χ² is exactly quadratic: profile interval = Wald interval.
            for side in 0..2 {
                assert!(
                    (p.ci95[side] - p.ci95_wald[side]).abs() < 2e-3 * p.stderr,
                    "{key} side {side}: {:?} vs {:?}",
                    p.ci95,
                    p.ci95_wald
                );
            }
            assert_eq!(p.ci95_hits_bound, [false, false]);
            assert!((p.identifiability - 1.0).abs() < 1e-9);
        }
        let ss_tot = target.weighted_total_ss();
        assert!((rep.r2 - (1.0 - chi2_exact / ss_tot)).abs() < 1e-9 * chi2_exact / ss_tot);
        let n = t.len() as f64;
        assert!((rep.aic - (n * (chi2_exact / n).ln() + 6.0)).abs() < 1e-8);
        assert!((rep.bic - (n * (chi2_exact / n).ln() + 3.0 * n.ln())).abs() < 1e-8);
        assert_eq!(rep.covariance_scaled, scaled);
    }
}

#[test]
fn log_scaled_parameter_gets_the_si_covariance() {
    // y = a t, a on a log box: se(a) = (Σ t²/σ²)^(-1/2) exactly (unscaled).
    let t = times(30, 1.0);
    let sigma = 0.1;
    let target = super::problems::noisy_target(&t, |t| 2.5 * t, sigma, 3);
    let spec = ParamSpec::new("a", 0.1, 100.0, UnitDimension::Dimensionless).unwrap();
    assert_eq!(spec.scale, crate::fit::Scale::Log);
    let rep = fit_proportional(&t, &target, spec);
    let stt: f64 = t.iter().map(|t| t * t / (sigma * sigma)).sum();
    let sty: f64 = t
        .iter()
        .zip(target.values())
        .map(|(t, y)| t * y / (sigma * sigma))
        .sum();
    let p = &rep.params["a"];
    assert!(
        (p.value - sty / stt).abs() < 1e-3 * p.stderr,
        "{} vs {}",
        p.value,
        sty / stt
    );
    assert!(
        (p.stderr - stt.powf(-0.5)).abs() < 1e-6 * p.stderr,
        "{} vs {}",
        p.stderr,
        stt.powf(-0.5)
    );
    // Unscaled: Δχ² = 3.8415 → half-width 1.95996 se.
    assert!((p.ci95[1] - p.value - 1.959_964 * p.stderr).abs() < 2e-3 * p.stderr);
    assert!((rep.profile_delta_chi2 - 3.841_459).abs() < 1e-5);
}

#[test]
fn a_log_scaled_wald_interval_is_taken_on_the_log_and_stays_positive() {
    // y = a t with a weakly determined a near the bottom of its log box:
    // x ± 1.96 se would go negative; on ln a it cannot
    let t = times(6, 1.0);
    let sigma = 2.0;
    let target = super::problems::noisy_target(&t, |t| 0.8 * t, sigma, 5);
    let spec = ParamSpec::new("a", 1e-3, 100.0, UnitDimension::Dimensionless).unwrap();
    let rep = fit_proportional(&t, &target, spec);
    let p = &rep.params["a"];
    let w = 1.959_964 * p.stderr / p.value;
    assert!(
        w > 1.0,
        "the test needs se > x/1.96: {} ± {}",
        p.value,
        p.stderr
    );
    assert!(p.ci95_wald[0] > 0.0, "{:?}", p.ci95_wald);
    let implied = [
        (p.value / p.ci95_wald[0]).ln(),
        (p.ci95_wald[1] / p.value).ln(),
    ];
    assert!(
        // symmetric on ln a, half-width q·se/a (q = z_0.975 to 1e-7)
        (implied[0] - w).abs() < 1e-7 * w && (implied[1] - w).abs() < 1e-7 * w,
        "{} ± {}: {:?}, w {w}, implied {implied:?}",
        p.value,
        p.stderr,
        p.ci95_wald
    );
}

/// `y = a t` fitted with σ taken as known (no χ²_red scaling), LM only.
fn fit_proportional(t: &[f64], target: &Target, spec: ParamSpec) -> crate::fit::FitReport {
    let model = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut().zip(t).for_each(|(o, t)| *o = x[0] * t);
        Ok(())
    });
    let options = FitOptions {
        global: None,
        scale_covariance: false,
        ..FitOptions::default()
    };
    fit(&model, target, &[spec], &options, &Progress::none()).unwrap()
}
