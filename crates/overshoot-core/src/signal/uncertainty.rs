//! Uncertainty of the features: spread over repeated recordings (the study
//! recorded 4–5), or a moving-block residual bootstrap of one recording.
//!
//! Bootstrap: residuals rᵢ = yᵢ − ŷᵢ of the smoothed trace; each replicate
//! y*ᵢ = ŷᵢ + r*ᵢ with r* built from blocks of `block_len` consecutive
//! residuals drawn with replacement (blocks keep short-range correlation);
//! missing samples stay missing. The features of `replicates` replicates give
//! the standard deviation of each feature.

use super::error::{Result, SignalError};
use super::features::{FeatureParams, Features, compute_features};
use super::smooth::smooth_trace;
use super::trace::Trace;
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// Mean, standard deviation (n − 1) and count of one feature.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
    pub n: usize,
}

impl Stat {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Stat {
        let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Stat {
                mean: f64::NAN,
                std: f64::NAN,
                n,
            };
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            f64::NAN
        };
        Stat { mean, std, n }
    }
}

/// Statistics of every feature.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureStats {
    pub y_peak_mm: Stat,
    pub t_peak_s: Stat,
    pub t_half_s: Stat,
    pub t_quarter_s: Stat,
    pub settling_time_s: Stat,
    pub ringing_freq_hz: Stat,
    pub damping_ratio: Stat,
    /// "recordings" or "bootstrap".
    pub method: String,
}

/// Statistics over a set of feature results.
pub fn stats_of(list: &[Features], method: &str) -> FeatureStats {
    let s = |f: &dyn Fn(&Features) -> Option<f64>| Stat::of(list.iter().filter_map(f));
    FeatureStats {
        y_peak_mm: s(&|f| Some(f.y_peak_mm)),
        t_peak_s: s(&|f| Some(f.t_peak_s)),
        t_half_s: s(&|f| f.t_half_s),
        t_quarter_s: s(&|f| f.t_quarter_s),
        settling_time_s: s(&|f| f.settling_time_s),
        ringing_freq_hz: s(&|f| f.ringing.map(|r| r.freq_hz)),
        damping_ratio: s(&|f| f.ringing.map(|r| r.damping_ratio)),
        method: method.into(),
    }
}

/// Moving-block residual bootstrap of one trace.
pub fn bootstrap(
    tr: &Trace,
    t_stop_s: Option<f64>,
    p: &FeatureParams,
    replicates: usize,
    block_len: usize,
    seed: u64,
) -> Result<FeatureStats> {
    if replicates < 2 || block_len == 0 {
        return Err(SignalError::InvalidParameter {
            field: "replicates / block_len",
            message: format!(
                "need replicates ≥ 2 and block_len ≥ 1 (got {replicates}, {block_len})"
            ),
        });
    }
    let h = if p.smooth_bandwidth_s > 0.0 {
        p.smooth_bandwidth_s
    } else {
        1.5 * tr.median_dt_s()
    };
    let fit = smooth_trace(tr, h);
    let res: Vec<f64> = tr
        .value_mm
        .iter()
        .zip(&fit.value_mm)
        .map(|(y, s)| y - s)
        .filter(|r| r.is_finite())
        .collect();
    if res.len() < block_len.max(8) {
        return Err(SignalError::TooFewSamples {
            what: "bootstrap residuals",
            have: res.len(),
            need: block_len.max(8),
        });
    }
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(replicates);
    for _ in 0..replicates {
        let mut draw = Vec::with_capacity(tr.len() + block_len);
        while draw.len() < tr.len() {
            let s = rng.below(res.len() - block_len + 1);
            draw.extend_from_slice(&res[s..s + block_len]);
        }
        let y: Vec<f64> = fit
            .value_mm
            .iter()
            .zip(&tr.value_mm)
            .zip(&draw)
            .map(|((s, y), r)| {
                if y.is_finite() && s.is_finite() {
                    s + r
                } else {
                    f64::NAN
                }
            })
            .collect();
        let rep = Trace {
            t_s: tr.t_s.clone(),
            value_mm: y,
        };
        if let Ok(f) = compute_features(&rep, t_stop_s, p) {
            out.push(f);
        }
    }
    Ok(stats_of(&out, "bootstrap"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_of_known_values() {
        let s = Stat::of([1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(s.n, 3);
        assert!((s.mean - 2.0).abs() < 1e-12 && (s.std - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bootstrap_spread_scales_with_noise() {
        let make = |amp: f64| {
            let mut rng = Rng::new(3);
            Trace::uniform(
                -0.05,
                1.0 / 640.0,
                (0..200)
                    .map(|i| {
                        let t = -0.05 + i as f64 / 640.0;
                        -0.26 * (-(t - 0.012).powi(2) / (2.0 * 0.0067f64.powi(2))).exp()
                            + amp * rng.normal()
                    })
                    .collect(),
            )
        };
        let p = FeatureParams {
            pencil: None,
            ..FeatureParams::default()
        };
        let lo = bootstrap(&make(0.001), Some(0.0), &p, 60, 3, 1).unwrap();
        let hi = bootstrap(&make(0.004), Some(0.0), &p, 60, 3, 1).unwrap();
        assert!(lo.y_peak_mm.n >= 55);
        assert!(hi.y_peak_mm.std > 2.0 * lo.y_peak_mm.std, "{lo:?} {hi:?}");
        assert!(lo.y_peak_mm.std < 0.002, "{lo:?}");
    }
}
