//! A multimodal objective: the frequency of a sinusoid. LM from a bad start
//! stops in a side minimum; the multi-start stage finds the global one.

use super::problems::{noisy_target, times};
use crate::fit::{ClosureModel, FitOptions, FitWarning, GlobalOptions, ParamSpec, fit};
use crate::progress::Progress;

#[test]
fn global_stage_finds_the_minimum_plain_lm_misses() {
    let t = times(200, 1.0);
    let target = noisy_target(&t, |t| (31.0 * t).sin(), 0.05, 21);
    let params = [
        ParamSpec::parse("amp=0.1..10,start=1").unwrap(),
        ParamSpec::parse("omega=1..100,start=10").unwrap(),
    ];
    let model = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut().zip(&t).for_each(|(o, t)| *o = x[0] * (x[1] * t).sin());
        Ok(())
    });
    let local = FitOptions { global: None, profile: false, ..FitOptions::default() };
    let rep_local = fit(&model, &target, &params, &local, &Progress::none()).unwrap();
    let omega_local = rep_local.params["omega"].value;
    assert!((omega_local - 31.0).abs() > 3.0, "plain LM found ω = {omega_local}; the test needs a bad start");
    assert!(rep_local.chi2_red > 10.0, "χ²_red {}", rep_local.chi2_red);
    // Its χ²_red says the model misses the data.
    assert!(rep_local.warnings.iter().any(|w| matches!(w, FitWarning::ChiSquareRedOutside { .. })));

    let global = FitOptions { global: Some(GlobalOptions::default()), ..FitOptions::default() };
    let rep = fit(&model, &target, &params, &global, &Progress::none()).unwrap();
    let omega = &rep.params["omega"];
    assert!((omega.value - 31.0).abs() < 4.0 * omega.stderr, "ω = {} ± {}", omega.value, omega.stderr);
    assert!((rep.chi2_red - 1.0).abs() < 0.4, "χ²_red {}", rep.chi2_red);
    assert!(rep.global_minima.len() >= 2, "{:?}", rep.global_minima);
    assert!(rep.global_minima[0].chi2 <= rep.global_minima[1].chi2);
    assert_eq!(rep.chi2, rep.global_minima[0].chi2);
    // Deterministic: the same inputs give the same optimum and evaluation count.
    let again = fit(&model, &target, &params, &global, &Progress::none()).unwrap();
    assert_eq!((again.x_si.clone(), again.evaluations), (rep.x_si.clone(), rep.evaluations));
}
