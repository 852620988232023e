//! Bad inputs and misbehaving models give typed errors or warnings, never panics.

use super::problems::times;
use crate::fit::{
    ClosureModel, FitError, FitModelError, FitOptions, FitWarning, ParamSpec, Target, fit,
};
use crate::progress::Progress;
use std::cell::Cell;
use std::sync::atomic::AtomicBool;

fn line_target(n: usize) -> (Vec<f64>, Target) {
    let t = times(n, 1.0);
    let y: Vec<f64> = t.iter().map(|t| 1.0 + 2.0 * t).collect();
    let target = Target::trace(&t, &y, &vec![0.1; n]).unwrap();
    (t, target)
}

fn specs() -> Vec<ParamSpec> {
    ["c0=-5..5", "c1=-5..5"]
        .map(|s| ParamSpec::parse(s).unwrap())
        .to_vec()
}

#[test]
fn nan_model_output_is_an_error_naming_the_output() {
    let (t, target) = line_target(10);
    let model = ClosureModel::new(t.len(), |_, out| {
        out.fill(1.0);
        out[3] = f64::NAN;
        Ok(())
    });
    let e = fit(
        &model,
        &target,
        &specs(),
        &FitOptions::default(),
        &Progress::none(),
    )
    .unwrap_err();
    assert!(
        matches!(e, FitError::NonFiniteOutput { output: 3, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("output 3"), "{e}");
}

#[test]
fn a_model_failing_at_the_start_is_an_error_with_the_point() {
    let (t, target) = line_target(10);
    let model = ClosureModel::new(t.len(), |_, _| {
        Err(FitModelError::Failed {
            reason: "solver diverged".into(),
        })
    });
    let options = FitOptions {
        global: None,
        ..FitOptions::default()
    };
    let e = fit(&model, &target, &specs(), &options, &Progress::none()).unwrap_err();
    assert!(
        matches!(&e, FitError::StartFailed { x_si, .. } if x_si == &vec![0.0, 0.0]),
        "{e}"
    );
    assert!(e.to_string().contains("solver diverged"));
}

#[test]
fn nan_in_part_of_the_box_is_a_rejected_step() {
    // y = p³(1 + t), truth p = 2, undefined for p > 2.5. Gauss–Newton from
    // p = 0.5 jumps to p ≈ 11 (NaN): that step must be rejected, not fatal.
    let t = times(5, 1.0);
    let y: Vec<f64> = t.iter().map(|t| 8.0 * (1.0 + t)).collect();
    let target = Target::trace(&t, &y, &vec![0.1; t.len()]).unwrap();
    let visited_nan = Cell::new(false);
    let model = ClosureModel::new(t.len(), |x, out| {
        let ok = x[0] <= 2.5;
        visited_nan.set(visited_nan.get() || !ok);
        out.iter_mut().zip(&t).for_each(|(o, t)| {
            *o = if ok {
                x[0].powi(3) * (1.0 + t)
            } else {
                f64::NAN
            }
        });
        Ok(())
    });
    let params = [ParamSpec::parse("p=0..20,start=0.5").unwrap()];
    let options = FitOptions {
        global: None,
        ..FitOptions::default()
    };
    let rep = fit(&model, &target, &params, &options, &Progress::none()).unwrap();
    assert!(
        visited_nan.get(),
        "the test must send LM into the NaN region"
    );
    assert!(rep.stop_reason.converged(), "{:?}", rep.stop_reason);
    assert!(
        (rep.params["p"].value - 2.0).abs() < 1e-8,
        "{}",
        rep.params["p"].value
    );
}

#[test]
fn bad_setups_are_refused_by_name() {
    let (t, target) = line_target(10);
    let line = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, t)| *o = x[0] + x[1] * t);
        Ok(())
    });
    let o = FitOptions::default();
    let p = Progress::none();
    assert_eq!(
        fit(&line, &target, &[], &o, &p).unwrap_err(),
        FitError::NoParameters
    );
    let dup = [specs()[0].clone(), specs()[0].clone()];
    assert!(
        matches!(fit(&line, &target, &dup, &o, &p), Err(FitError::DuplicateKey { key }) if key == "c0")
    );
    let short = ClosureModel::new(3, |_, _| Ok(()));
    assert!(matches!(
        fit(&short, &target, &specs(), &o, &p),
        Err(FitError::SizeMismatch {
            n_outputs: 3,
            n_data: 10
        })
    ));
    let one = Target::trace(&[0.0], &[1.0], &[0.1]).unwrap();
    let one_model = ClosureModel::new(1, |_, _| Ok(()));
    assert!(matches!(
        fit(&one_model, &one, &specs(), &o, &p),
        Err(FitError::TooFewData {
            n_data: 1,
            n_params: 2
        })
    ));
}

#[test]
fn cancel_and_budget() {
    let (t, target) = line_target(10);
    let line = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, t)| *o = x[0] + x[1] * t.powi(3));
        Ok(())
    });
    let flag = AtomicBool::new(true);
    let sink = |_: f64, _: &str| {};
    let cancelled = Progress::new(&sink, Some(&flag));
    assert_eq!(
        fit(&line, &target, &specs(), &FitOptions::default(), &cancelled).unwrap_err(),
        FitError::Cancelled
    );
    // A tiny budget stops the optimiser and says so.
    let options = FitOptions {
        global: None,
        max_evaluations: 3,
        profile: false,
        ..FitOptions::default()
    };
    let rep = fit(&line, &target, &specs(), &options, &Progress::none()).unwrap();
    assert!(
        rep.warnings
            .iter()
            .any(|w| matches!(w, FitWarning::NotConverged { .. })),
        "{:?}",
        rep.warnings
    );
    let options = FitOptions {
        max_evaluations: 0,
        ..options
    };
    assert!(matches!(
        fit(&line, &target, &specs(), &options, &Progress::none()),
        Err(FitError::NoBudget { .. })
    ));
}

#[test]
fn features_target_and_json_keys() {
    // Three named features, three parameters: an exact fit with no degrees of freedom.
    let target = Target::features(
        &["Y_peak", "t_half", "t_quarter"],
        &[-0.26, 0.0158, 0.0252],
        &[0.01, 0.001, 0.001],
    )
    .unwrap();
    let model = ClosureModel::new(3, |x, out| {
        out.copy_from_slice(&[-x[0], x[1], x[1] + x[2]]);
        Ok(())
    });
    let params = [
        "peak=0.01..1",
        "half=1ms..100ms",
        "extra=-50ms..50ms,nuisance",
    ]
    .map(|s| ParamSpec::parse(s).unwrap());
    let rep = fit(
        &model,
        &target,
        &params,
        &FitOptions::default(),
        &Progress::none(),
    )
    .unwrap();
    assert!((rep.params["peak"].value - 0.26).abs() < 1e-8);
    assert!((rep.params["half"].value - 0.0158).abs() < 1e-10);
    assert!((rep.nuisance["extra"].value - 0.0094).abs() < 1e-10);
    assert!(!rep.params.contains_key("extra"));
    assert!(rep.warnings.contains(&FitWarning::NoDegreesOfFreedom));
    let json = serde_json::to_value(&rep).unwrap();
    for key in [
        "params",
        "chi2_red",
        "aic",
        "bic",
        "r2",
        "correlation",
        "evaluations",
        "wall_s",
        "nuisance",
        "residuals",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    let half = &json["params"]["half"];
    for key in ["value", "stderr", "ci95", "unit", "identifiability"] {
        assert!(half.get(key).is_some(), "params.half.{key}");
    }
    assert_eq!(half["unit"], "s");
    assert_eq!(half["ci95"].as_array().unwrap().len(), 2);
}
