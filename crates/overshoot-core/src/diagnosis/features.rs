//! The "where" of a diagnosis by **feature**: the study's overshoot
//! features (Y_peak, t½, t¼, settling time, ringing frequency and damping
//! ratio; `signal::features`) of the recorded Δx and of the model's Δx at
//! the same samples, their difference over the feature's measurement
//! uncertainty.
//!
//! Uncertainty: a parametric bootstrap of the model trace. `replicates`
//! copies of the model's Δx plus Gaussian noise of each sample's σ (the σ
//! the fit weights by) are reduced to features; their standard deviation
//! is the standard error a recording of that motion would have. The
//! difference recorded − model over it is `z`, significant when the
//! two-sided p-value is below 0.01 over the number of features compared
//! (Bonferroni, as the phase table). A feature found on one side only (the
//! recording rings and the model does not, or it never settles) is
//! significant when the replicates show it that rarely (or that often):
//! fewer than that level's share of them agree with the recording.

use serde::Serialize;

use crate::fit::quantile::chi2_cdf;
use crate::rng::Rng;
use crate::signal::uncertainty::Stat;
use crate::signal::{FeatureParams, Features, Trace, compute_features};

/// One feature of the recording against the model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeatureResidual {
    pub feature: &'static str,
    /// Unit of the values ("mm", "s", "Hz", "" for the damping ratio).
    pub unit: &'static str,
    pub recorded: Option<f64>,
    pub model: Option<f64>,
    /// Standard error of the feature (bootstrap), when both sides have it.
    pub sigma: Option<f64>,
    pub z: Option<f64>,
    /// Two-sided p-value of `z`, or for a one-sided feature the share of
    /// replicates that agree with the recording.
    pub p_value: Option<f64>,
    pub significant: bool,
}

type Extract = fn(&Features) -> Option<f64>;

/// The compared features: name, unit, value.
const FEATURES: [(&str, &str, Extract); 6] = [
    ("y_peak", "mm", |f| Some(f.y_peak_mm)),
    ("t_half", "s", |f| f.t_half_s),
    ("t_quarter", "s", |f| f.t_quarter_s),
    ("settling_time", "s", |f| f.settling_time_s),
    ("ringing_freq", "Hz", |f| f.ringing.map(|r| r.freq_hz)),
    ("damping_ratio", "", |f| f.ringing.map(|r| r.damping_ratio)),
];

/// The features of the trace `(tau_s, y_mm)` on the stop axis, if any.
fn features_of(tau_s: &[f64], y_mm: &[f64]) -> Option<Features> {
    let trace = Trace::new(tau_s.to_vec(), y_mm.to_vec()).ok()?;
    compute_features(&trace, Some(0.0), &FeatureParams::default()).ok()
}

/// The feature table of `recorded_mm` against `model_mm` (both at
/// `tau_s`, stop axis), `sigma_mm` per sample; `replicates` bootstrap
/// copies drawn from `seed`. Empty when the features cannot be computed
/// on the recording or the model (too few samples).
pub fn feature_table(
    tau_s: &[f64],
    recorded_mm: &[f64],
    model_mm: &[f64],
    sigma_mm: &[f64],
    replicates: usize,
    seed: u64,
) -> Vec<FeatureResidual> {
    let (Some(rec), Some(model)) = (
        features_of(tau_s, recorded_mm),
        features_of(tau_s, model_mm),
    ) else {
        return Vec::new();
    };
    let mut rng = Rng::new(seed);
    let copies: Vec<Features> = (0..replicates)
        .filter_map(|_| {
            let y: Vec<f64> = model_mm
                .iter()
                .zip(sigma_mm)
                .map(|(m, s)| m + s * rng.normal())
                .collect();
            features_of(tau_s, &y)
        })
        .collect();
    let compared = FEATURES
        .iter()
        .filter(|(_, _, get)| get(&rec).is_some() || get(&model).is_some())
        .count()
        .max(1);
    let level = 0.01 / compared as f64;
    FEATURES
        .iter()
        .filter_map(|&(feature, unit, get)| {
            let (r, m) = (get(&rec), get(&model));
            if r.is_none() && m.is_none() {
                return None;
            }
            let values: Vec<f64> = copies.iter().filter_map(get).collect();
            let share_with = values.len() as f64 / copies.len().max(1) as f64;
            let row = match (r, m) {
                (Some(r), Some(m)) => {
                    // the copies' spread, from 3 copies up
                    let sigma = Some(Stat::of(values.iter().copied()))
                        .filter(|s| s.n >= 3 && s.std > 0.0)
                        .map(|s| s.std);
                    let z = sigma.map(|s| (r - m) / s);
                    let p = z.map(|z| 1.0 - chi2_cdf(z * z, 1.0));
                    FeatureResidual {
                        feature,
                        unit,
                        recorded: Some(r),
                        model: Some(m),
                        sigma,
                        z,
                        p_value: p,
                        significant: p.is_some_and(|p| p < level),
                    }
                }
                _ => {
                    // the share of replicates that agree with the recording
                    let agree = if r.is_some() {
                        share_with
                    } else {
                        1.0 - share_with
                    };
                    FeatureResidual {
                        feature,
                        unit,
                        recorded: r,
                        model: m,
                        sigma: None,
                        z: None,
                        p_value: Some(agree),
                        significant: !copies.is_empty() && agree < level,
                    }
                }
            };
            Some(row)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped overshoot after the stop: depth `peak_mm`, 40 Hz, ζ 0.3.
    fn overshoot(tau: &[f64], peak_mm: f64) -> Vec<f64> {
        let w = 2.0 * std::f64::consts::PI * 40.0;
        tau.iter()
            .map(|&t| {
                if t <= 0.0 {
                    0.0
                } else {
                    -peak_mm * (-0.3 * w * t).exp() * (w * (1.0f64 - 0.09).sqrt() * t).sin()
                }
            })
            .collect()
    }

    fn noisy(y: &[f64], sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        y.iter().map(|v| v + sigma * rng.normal()).collect()
    }

    #[test]
    fn a_deeper_overshoot_shows_in_y_peak_and_a_matching_one_in_nothing() {
        let tau: Vec<f64> = (0..260).map(|k| -0.01 + k as f64 / 640.0).collect();
        let sigma = vec![0.3e-3; tau.len()];
        let model = overshoot(&tau, 6e-3);
        // the same motion recorded with noise: nothing significant
        let same = feature_table(&tau, &noisy(&model, 0.3e-3, 3), &model, &sigma, 64, 1);
        assert!(same.iter().any(|f| f.feature == "y_peak"), "{same:?}");
        assert!(same.iter().all(|f| !f.significant), "{same:?}");
        // a 30 % deeper overshoot: Y_peak far outside its error
        let deeper = overshoot(&tau, 7.8e-3);
        let table = feature_table(&tau, &noisy(&deeper, 0.3e-3, 3), &model, &sigma, 64, 1);
        let y = table.iter().find(|f| f.feature == "y_peak").unwrap();
        assert!(y.significant && y.z.unwrap().abs() > 5.0, "{y:?}");
        // deterministic for one seed
        assert_eq!(
            table,
            feature_table(&tau, &noisy(&deeper, 0.3e-3, 3), &model, &sigma, 64, 1)
        );
    }
}
