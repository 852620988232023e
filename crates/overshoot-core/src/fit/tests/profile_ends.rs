//! The profile search's interval ends checked independently: at each end
//! the profile, recomputed by a separate tightly converged fit with the
//! parameter held there, must sit on the threshold `c = t²_{ν,0.975}·s²`
//! (times the parameter's correlated-residual factor, `fit::hac`).

use super::problems::{DampedSine, noisy_target, times};
use crate::fit::quantile::student_t_quantile;
use crate::fit::{ClosureModel, FitOptions, LmOptions, ParamSpec, fit};
use crate::progress::Progress;

const TRUTH: [f64; 4] = DampedSine::TRUTH;
const KEYS: [&str; 4] = DampedSine::KEYS;
const BOXES: [&str; 4] = DampedSine::BOXES;

/// min over the other parameters of χ² with parameter `k` held at `value`,
/// from `start` (the optimum), converged far tighter than a fit's default.
fn held_chi2(t: &[f64], target: &crate::fit::Target, k: usize, value: f64, start: &[f64]) -> f64 {
    let model = ClosureModel::new(t.len(), |y: &[f64], out: &mut [f64]| {
        let mut x = y.to_vec();
        x.insert(k, value);
        for (o, &ti) in out.iter_mut().zip(t) {
            *o = DampedSine::value(&x, ti);
        }
        Ok(())
    });
    let specs: Vec<ParamSpec> = (0..4)
        .filter(|&j| j != k)
        .map(|j| {
            ParamSpec::parse(BOXES[j])
                .unwrap()
                .with_start(start[j])
                .unwrap()
        })
        .collect();
    let options = FitOptions {
        global: None,
        profile: false,
        lm: LmOptions {
            chi2_red_tol: 0.0,
            ..LmOptions::default()
        },
        ..FitOptions::default()
    };
    fit(&model, target, &specs, &options, &Progress::none())
        .unwrap()
        .chi2
}

#[test]
fn profile_interval_ends_lie_on_the_threshold() {
    let t = times(200, 0.4);
    for seed in [5u64, 6, 7] {
        let target = noisy_target(&t, |t| DampedSine::value(&TRUTH, t), 0.05, seed);
        let options = FitOptions {
            global: None,
            ..FitOptions::default()
        };
        let specs = DampedSine::specs_started_at_truth_times(1.02);
        let rep = fit(
            &DampedSine { t: t.clone() },
            &target,
            &specs,
            &options,
            &Progress::none(),
        )
        .unwrap();
        let q = student_t_quantile(0.975, rep.dof as f64);
        let c = q * q * rep.chi2_red;
        let optimum: Vec<f64> = KEYS.iter().map(|k| rep.params[*k].value).collect();
        for (k, key) in KEYS.iter().enumerate() {
            let p = &rep.params[*key];
            let c_k = c * p.interval_inflation;
            assert!(
                (1.0..1.5).contains(&p.interval_inflation),
                "white noise: {}",
                p.interval_inflation
            );
            for side in 0..2 {
                assert!(!p.ci95_hits_bound[side], "seed {seed} {key}");
                let delta = held_chi2(&t, &target, k, p.ci95[side], &optimum) - rep.chi2;
                assert!(
                    (delta - c_k).abs() <= 3e-3 * c_k,
                    "seed {seed} {key} end {side} at {}: Δχ² {delta} against c {c_k}",
                    p.ci95[side]
                );
            }
        }
    }
}
