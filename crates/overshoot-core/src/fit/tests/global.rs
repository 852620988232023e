//! A bimodal objective: one Gaussian bump fitted to data holding two (heights
//! 1 at t = 0.3 and 0.6 at t = 0.7). χ²(τ) has a local minimum at τ ≈ 0.7 and
//! the global one at τ ≈ 0.3. LM started at τ = 0.8 stops in the local one;
//! the multi-start stage finds the global one.

use super::problems::{noisy_target, times};
use crate::fit::{ClosureModel, FitOptions, GlobalOptions, ParamSpec, fit};
use crate::progress::Progress;

const WIDTH: f64 = 0.05;

fn bump(t: f64, centre: f64) -> f64 {
    (-0.5 * ((t - centre) / WIDTH).powi(2)).exp()
}

#[test]
fn global_stage_finds_the_minimum_plain_lm_misses() {
    let t = times(200, 1.0);
    let target = noisy_target(&t, |t| bump(t, 0.3) + 0.6 * bump(t, 0.7), 0.02, 21);
    let params = [
        ParamSpec::parse("amp=0.1..10,start=0.5").unwrap(),
        ParamSpec::parse("centre=0..1,start=0.8").unwrap(),
    ];
    let model = ClosureModel::new(t.len(), |x, out| {
        out.iter_mut()
            .zip(&t)
            .for_each(|(o, &t)| *o = x[0] * bump(t, x[1]));
        Ok(())
    });
    let local = FitOptions {
        global: None,
        ..FitOptions::default()
    };
    let rep_local = fit(&model, &target, &params, &local, &Progress::none()).unwrap();
    let centre_local = rep_local.params["centre"].value;
    assert!(
        (centre_local - 0.7).abs() < 0.01,
        "plain LM: centre {centre_local}"
    );
    assert!(rep_local.stop_reason.converged());

    let global = FitOptions {
        global: Some(GlobalOptions::default()),
        ..FitOptions::default()
    };
    let rep = fit(&model, &target, &params, &global, &Progress::none()).unwrap();
    assert!(
        (rep.params["centre"].value - 0.3).abs() < 0.01,
        "global: centre {}",
        rep.params["centre"].value
    );
    assert!(
        (rep.params["amp"].value - 1.0).abs() < 0.05,
        "global: amp {}",
        rep.params["amp"].value
    );
    assert!(
        rep.chi2 < 0.5 * rep_local.chi2,
        "{} vs {}",
        rep.chi2,
        rep_local.chi2
    );
    // Both minima are listed, best first, and the report is the best.
    assert!(rep.global_minima.len() >= 2, "{:?}", rep.global_minima);
    assert_eq!(rep.chi2, rep.global_minima[0].chi2);
    assert!(
        rep.global_minima
            .iter()
            .any(|m| (m.x_si[1] - 0.7).abs() < 0.01)
    );
    // Deterministic: the same inputs give the same optimum and evaluation count.
    let again = fit(&model, &target, &params, &global, &Progress::none()).unwrap();
    assert_eq!(
        (again.x_si.clone(), again.evaluations),
        (rep.x_si.clone(), rep.evaluations)
    );
}

/// The bump of the test above on a baseline 3.0 that a nuisance offset with
/// a wide box (±100) must absorb, declared as an additive offset.
struct OffsetBump {
    t: Vec<f64>,
}

impl crate::fit::FitModel for OffsetBump {
    fn n_outputs(&self) -> usize {
        self.t.len()
    }
    fn evaluate(&self, x: &[f64], out: &mut [f64]) -> Result<(), crate::fit::FitModelError> {
        out.iter_mut()
            .zip(&self.t)
            .for_each(|(o, &t)| *o = x[0] * bump(t, x[1]) + x[2]);
        Ok(())
    }
    fn additive_offsets(&self) -> Vec<crate::fit::model::AdditiveOffset> {
        vec![crate::fit::model::AdditiveOffset {
            param: 2,
            outputs: 0..self.t.len(),
            gain: 1.0,
        }]
    }
}

#[test]
fn global_stage_solves_declared_offsets_and_designs_over_the_physics_only() {
    let t = times(200, 1.0);
    let target = noisy_target(&t, |t| bump(t, 0.3) + 0.6 * bump(t, 0.7) + 3.0, 0.02, 22);
    let params = [
        ParamSpec::parse("amp=0.1..10,start=0.5").unwrap(),
        ParamSpec::parse("centre=0..1,start=0.8").unwrap(),
        ParamSpec::parse("b=-100..100,start=0").unwrap().nuisance(),
    ];
    let options = FitOptions {
        global: Some(GlobalOptions {
            n_seeds: 24,
            n_refine: 2,
            seed: 0,
        }),
        ..FitOptions::default()
    };
    let rep = fit(
        &OffsetBump { t: t.clone() },
        &target,
        &params,
        &options,
        &Progress::none(),
    )
    .unwrap();
    assert!(
        (rep.params["centre"].value - 0.3).abs() < 0.01,
        "centre {}",
        rep.params["centre"].value
    );
    // b is a nuisance (in x_si, not reported); the unfitted second bump
    // adds its mean over the samples, 0.6·0.05·√(2π) ≈ 0.075
    assert!((rep.x_si[2] - 3.075).abs() < 0.03, "b {}", rep.x_si[2]);
    // 24 design points in two dimensions: every seed of the refinements
    // (the best listed minima) sits at a projected offset, not at the
    // design's random b
    assert!(
        rep.global_minima
            .iter()
            .all(|m| (m.x_si[2] - 3.0).abs() < 0.5),
        "{:?}",
        rep.global_minima
    );
}
