//! Intervals that stay honest when the residuals of a trace are correlated
//! in time.
//!
//! The covariance `s²(JᵀJ)⁻¹` and the profile threshold `t²·s²` assume
//! independent residuals. A recorded trace rarely has them: a detector's
//! sub-pixel bias changes slowly as the spots move, and any model error is
//! smooth in time, so neighbouring frames err alike and the data hold fewer
//! independent samples than frames. The heteroskedasticity-and-
//! autocorrelation-consistent ("sandwich") covariance accounts for that:
//!
//! ```text
//! Σ_HAC = B Ω B,   B = (JᵀJ)⁻¹,   Ω = Γ₀ + Σ_{l=1..L} w_l (Γ_l + Γ_lᵀ),
//! Γ_l = Σ_i (J_i r_i)(J_{i+l} r_{i+l})ᵀ,   w_l = 1 − l/(L+1)   (Bartlett)
//! ```
//!
//! (Newey & West 1987) over the weighted residuals `r` and Jacobian rows
//! `J_i` in sample order; pairs across a backwards step in time (the next
//! channel of a multi-channel target) are left out. The bandwidth `L` is
//! Andrews' (1991) plug-in for the Bartlett kernel from the lag-1
//! autocorrelation ρ of `r`: `L = 1.1447 (α N)^{1/3}`,
//! `α = 4ρ²/((1 − ρ)²(1 + ρ)²)`, at most N/4.
//!
//! Each parameter's variance is then inflated by
//! `f_k = max(1, Σ_HAC,kk / Σ_kk)` — never narrowed below the independent
//! case — and its profile threshold `c` by the same factor, the
//! magnitude adjustment of a profile likelihood under a misspecified
//! dependence (Chandler & Bate 2007). Targets without sample times
//! (features) are left as they are.

use nalgebra::DMatrix;

/// What the correction found.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Inflation {
    /// Lag-1 autocorrelation of the weighted residuals.
    pub lag1: f64,
    /// Bartlett bandwidth used (samples).
    pub bandwidth: usize,
    /// Variance factor per parameter (≥ 1).
    pub factor: Vec<f64>,
}

/// Lag-1 autocorrelation of `r` over consecutive samples with `t`
/// increasing (all of them when `t` is `None`).
fn lag1_autocorrelation(r: &[f64], t: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (i, ri) in r.iter().enumerate() {
        den += ri * ri;
        if i + 1 < r.len() && t[i + 1] > t[i] {
            num += ri * r[i + 1];
        }
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// Andrews' Bartlett bandwidth for `n` samples with lag-1 autocorrelation `rho`.
fn bandwidth(rho: f64, n: usize) -> usize {
    let rho = rho.clamp(-0.97, 0.97);
    let alpha = 4.0 * rho * rho / ((1.0 - rho).powi(2) * (1.0 + rho).powi(2));
    let l = 1.1447 * (alpha * n as f64).cbrt();
    (l.floor() as usize).min(n / 4)
}

/// The correction for a fit with weighted Jacobian `jac_z` (N × n, unit-box
/// coordinates), weighted residuals `r` at the optimum, sample times `t`
/// and naive covariance `covariance_z` (`s²·(JᵀJ)⁺`, scale `s2`). `None`
/// when the covariance could not be formed (a zero or non-finite variance).
pub(crate) fn hac_inflation(
    jac_z: &DMatrix<f64>,
    r: &[f64],
    t: &[f64],
    covariance_z: &DMatrix<f64>,
    s2: f64,
) -> Option<Inflation> {
    let (rows, n) = (jac_z.nrows(), jac_z.ncols());
    if rows != r.len() || rows != t.len() || rows < 8 || s2.is_nan() || s2 <= 0.0 {
        return None;
    }
    let lag1 = lag1_autocorrelation(r, t);
    let l_max = bandwidth(lag1, rows);
    // scores g_i = J_i r_i
    let g = DMatrix::from_fn(rows, n, |i, k| jac_z[(i, k)] * r[i]);
    let mut omega = g.transpose() * &g;
    for l in 1..=l_max {
        let w = 1.0 - l as f64 / (l_max + 1) as f64;
        let mut gamma = DMatrix::<f64>::zeros(n, n);
        for i in 0..rows - l {
            // only pairs within one channel (time increasing over the lag)
            if t[i + l] <= t[i] || (i..i + l).any(|m| t[m + 1] <= t[m]) {
                continue;
            }
            for a in 0..n {
                for b in 0..n {
                    gamma[(a, b)] += g[(i, a)] * g[(i + l, b)];
                }
            }
        }
        omega += (&gamma + gamma.transpose()) * w;
    }
    let bread = covariance_z / s2;
    let hac = &bread * omega * &bread;
    let factor: Option<Vec<f64>> = (0..n)
        .map(|k| {
            let naive = covariance_z[(k, k)];
            let f = hac[(k, k)] / naive;
            (naive > 0.0 && f.is_finite()).then_some(f.max(1.0))
        })
        .collect();
    Some(Inflation {
        lag1,
        bandwidth: l_max,
        factor: factor?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::rng::Rng;

    /// y = a + noise: the variance of the mean of AR(1) noise is
    /// σ²/N·(1 + ρ)/(1 − ρ) for large N; white noise leaves it alone.
    fn mean_inflation(rho: f64, seed: u64) -> Inflation {
        let n = 2000;
        let mut rng = Rng::new(seed);
        let mut e = vec![0.0; n];
        for i in 0..n {
            let prev = if i > 0 { e[i - 1] } else { 0.0 };
            e[i] = rho * prev + (1.0 - rho * rho).sqrt() * rng.normal();
        }
        let mean = e.iter().sum::<f64>() / n as f64;
        let r: Vec<f64> = e.iter().map(|v| v - mean).collect();
        let s2 = r.iter().map(|v| v * v).sum::<f64>() / (n - 1) as f64;
        let jac = DMatrix::from_element(n, 1, 1.0);
        let cov = DMatrix::from_element(1, 1, s2 / n as f64);
        let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
        hac_inflation(&jac, &r, &t, &cov, s2).unwrap()
    }

    #[test]
    fn white_residuals_are_not_inflated_much() {
        for seed in 0..4 {
            let inf = mean_inflation(0.0, seed);
            assert!(inf.lag1.abs() < 0.1, "{inf:?}");
            assert!(inf.factor[0] < 1.3, "{inf:?}");
        }
    }

    #[test]
    fn ar1_residuals_inflate_the_variance_of_a_mean_by_about_the_known_factor() {
        for rho in [0.5, 0.8] {
            let expected = (1.0 + rho) / (1.0 - rho);
            let mut got = Vec::new();
            for seed in 0..6 {
                let inf = mean_inflation(rho, 10 + seed);
                assert!((inf.lag1 - rho).abs() < 0.1, "{inf:?}");
                got.push(inf.factor[0]);
            }
            let mean = got.iter().sum::<f64>() / got.len() as f64;
            // Bartlett HAC is biased low at a finite bandwidth; within 35 %.
            assert!(
                mean > 0.65 * expected && mean < 1.2 * expected,
                "ρ {rho}: mean factor {mean} against {expected} ({got:?})"
            );
        }
    }

    #[test]
    fn pairs_across_channels_are_not_counted() {
        // two channels with opposite, perfectly anti-correlated halves: a
        // lag across the join would see a correlation that is not there
        let t: Vec<f64> = (0..20).chain(0..20).map(|i| i as f64).collect();
        let r: Vec<f64> = (0..40)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!((lag1_autocorrelation(&r, &t) - (-38.0 / 40.0)).abs() < 1e-12);
    }

    #[test]
    fn too_few_samples_or_a_singular_covariance_give_none() {
        let jac = DMatrix::from_element(5, 1, 1.0);
        let cov = DMatrix::from_element(1, 1, 1.0);
        let t: Vec<f64> = (0..5).map(|i| i as f64).collect();
        assert!(hac_inflation(&jac, &[0.1; 5], &t, &cov, 1.0).is_none());
        let jac = DMatrix::from_element(10, 1, 1.0);
        let zero = DMatrix::from_element(1, 1, 0.0);
        let t: Vec<f64> = (0..10).map(|i| i as f64).collect();
        assert!(hac_inflation(&jac, &[0.1; 10], &t, &zero, 1.0).is_none());
    }
}
