//! Parameters that trade off on the data must be reported as such.

use super::problems::{noisy_target, times};
use crate::fit::{ClosureModel, FitOptions, FitWarning, ParamSpec, fit};
use crate::progress::Progress;

/// y = a·b·t fitted for a and b: only a·b = 6 is fixed by the data.
fn fit_of_a_product() -> crate::fit::FitReport {
    let t = times(50, 1.0);
    let target = noisy_target(&t, |t| 2.0 * 3.0 * t, 0.05, 5);
    let params = ["a=0.1..10", "b=0.1..10"].map(|s| ParamSpec::parse(s).unwrap());
    let model = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, t)| *o = x[0] * x[1] * t);
        Ok(())
    });
    let options = FitOptions {
        global: None,
        ..FitOptions::default()
    };
    fit(&model, &target, &params, &options, &Progress::none()).unwrap()
}

#[test]
fn product_of_two_parameters_is_flagged_and_its_profile_runs_to_the_box() {
    let rep = fit_of_a_product();
    let (a, b) = (&rep.params["a"], &rep.params["b"]);
    assert!(
        (a.value * b.value - 6.0).abs() < 0.05,
        "a·b = {}",
        a.value * b.value
    );
    assert_eq!(rep.rank, 1);
    // Equal log boxes: the solution space is (1, 1)/√2, ι = 0.707 each.
    for p in [a, b] {
        assert!(
            (p.identifiability - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3,
            "{}",
            p.identifiability
        );
    }
    assert!(rep.correlation[0][1].abs() > 0.999);
    let w = &rep.warnings;
    assert!(
        w.iter()
            .any(|w| matches!(w, FitWarning::Correlated { rho, .. } if rho.abs() > 0.99)),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|w| matches!(w, FitWarning::NotIdentifiable { key, .. } if key == "a"))
    );
    assert!(w.iter().any(|w| matches!(
        w,
        FitWarning::RankDeficient {
            rank: 1,
            n_params: 2
        }
    )));
    // The profile of a: b takes up the slack until b = 10 ⇒ a ≳ 6/10, and a = 10 is reachable.
    assert!(
        a.ci95[0] > 0.55 && a.ci95[0] < 0.62,
        "a lower end {}",
        a.ci95[0]
    );
    assert_eq!(a.ci95_hits_bound, [false, true]);
    assert_eq!(a.ci95[1], 10.0);
    let msgs = rep.warning_messages().join("\n");
    assert!(msgs.contains("parameters a and b correlated"), "{msgs}");
}

#[test]
fn nearly_collinear_parameters_are_reported_correlated() {
    // y = p t + q (t + 0.05 t²): columns nearly parallel, full rank.
    let t = times(60, 1.0);
    let target = noisy_target(&t, |t| 1.0 * t + 2.0 * (t + 0.05 * t * t), 0.02, 9);
    let params = ["p=-10..10", "q=-10..10"].map(|s| ParamSpec::parse(s).unwrap());
    let model = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, t)| *o = x[0] * t + x[1] * (t + 0.05 * t * t));
        Ok(())
    });
    let options = FitOptions {
        global: None,
        ..FitOptions::default()
    };
    let rep = fit(&model, &target, &params, &options, &Progress::none()).unwrap();
    assert_eq!(rep.rank, 2);
    let rho = rep.correlation[0][1];
    assert!(rho < -0.95, "ρ = {rho}");
    assert!(
        rep.warnings
            .iter()
            .any(|w| matches!(w, FitWarning::Correlated { .. }))
    );
    // Uncorrelated control: p t + q alone are well separated.
    let model2 = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, t)| *o = x[0] * t + x[1]);
        Ok(())
    });
    let rep2 = fit(&model2, &target, &params, &options, &Progress::none()).unwrap();
    assert!(
        !rep2
            .warnings
            .iter()
            .any(|w| matches!(w, FitWarning::Correlated { .. })),
        "{:?}",
        rep2.warning_messages()
    );
}

/// The space mapping's unit of movement (`space_mapping::shift_scales`)
/// takes the profile interval where the Jacobian's standard error has
/// collapsed along a trade-off: never below either, NaN for an unknown key.
#[test]
fn the_mapping_scale_of_a_traded_off_parameter_comes_from_its_profile() {
    let rep = fit_of_a_product();
    let keys = ["a".to_string(), "b".to_string(), "c".to_string()];
    let scales = crate::fit::space_mapping::shift_scales(&rep, &keys);
    for (k, key) in keys[..2].iter().enumerate() {
        let p = &rep.params[key];
        let half = 0.5 * (p.ci95[1] - p.ci95[0]) / 1.96;
        println!(
            "{key}: stderr {:e}, profile half-width {half:e}, scale {:e}",
            p.stderr, scales[k]
        );
        assert!(
            half > 1.0,
            "the profile runs far along the trade-off: {half}"
        );
        assert_eq!(
            scales[k],
            half.max(if p.stderr.is_finite() { p.stderr } else { 0.0 })
        );
    }
    assert!(scales[2].is_nan());
}
