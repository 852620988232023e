//! A robust loss for recorded traces: Huber's.
//!
//! A video trace has frames whose error the detector's σ does not cover —
//! a spot merged with a stray reflection, a frame half-dropped — and a
//! handful of 5–15 σ residuals then carry most of χ², pull least squares
//! and inflate χ²_red for all. Huber's loss `ρ(r) = r²` for `|r| ≤ k`,
//! `2k|r| − k²` beyond, keeps least squares' efficiency on the rest (95 %
//! at Gaussian noise for `k = 1.345 s`) and bounds an outlier's pull.
//!
//! It runs inside the same least-squares machinery by transforming each
//! weighted residual to `r̃ = sign(r)·√ρ(r)`, so `Σ r̃² = Σ ρ(r)` and the
//! Jacobian, LM, profiles and covariance see `r̃` (as scipy's
//! `least_squares` does for its robust losses). The threshold is fixed
//! once per fit: `k = 1.345 × 1.4826 × median |r|` of the least-squares
//! optimum's residuals (a robust scale), so the loss does not move while
//! LM runs. The covariance of an M-estimator is a sandwich; the intervals
//! get it through `fit::hac`, whose lag-0 term is exactly that
//! (heteroskedasticity-consistent) sandwich.

/// Huber's tuning constant in units of the robust residual scale.
pub const HUBER_K: f64 = 1.345;

/// `r ← sign(r)·√(2k|r| − k²)` where `|r| > k`.
pub(crate) fn huberise(r: &mut [f64], k: f64) {
    for v in r.iter_mut() {
        let a = v.abs();
        if a > k {
            *v = v.signum() * (2.0 * k * a - k * k).sqrt();
        }
    }
}

/// The robust scale of weighted residuals: 1.4826 × median |r| (the
/// normal-consistent MAD about zero); `None` for fewer than 10 values or a
/// zero scale.
pub(crate) fn robust_scale(r: &[f64]) -> Option<f64> {
    if r.len() < 10 {
        return None;
    }
    let mut a: Vec<f64> = r
        .iter()
        .map(|v| v.abs())
        .filter(|v| v.is_finite())
        .collect();
    a.sort_by(f64::total_cmp);
    let n = a.len();
    let median = if n % 2 == 1 {
        a[n / 2]
    } else {
        0.5 * (a[n / 2 - 1] + a[n / 2])
    };
    let s = 1.4826 * median;
    (s > 0.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transform_is_huber_loss_and_continuous_at_the_threshold() {
        let k = 1.5;
        let mut r = vec![-4.0, -1.5, -0.3, 0.0, 1.0, 1.5, 1.5000001, 10.0];
        let orig = r.clone();
        huberise(&mut r, k);
        for (a, b) in orig.iter().zip(&r) {
            let rho = if a.abs() <= k {
                a * a
            } else {
                2.0 * k * a.abs() - k * k
            };
            assert!((b * b - rho).abs() < 1e-12, "{a}: {b}");
            assert_eq!(a.signum(), b.signum());
        }
        assert!((r[6] - 1.5).abs() < 1e-6);
    }

    #[test]
    fn the_scale_ignores_outliers() {
        // ±1 with two huge outliers: MAD scale 1.4826
        let mut r = vec![1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
        r.extend([100.0, -300.0]);
        assert!((robust_scale(&r).unwrap() - 1.4826).abs() < 1e-12);
        assert!(robust_scale(&r[..5]).is_none());
        assert!(robust_scale(&[0.0; 12]).is_none());
    }
}
