//! How large the noise really is, and whether a residual is only noise.
//!
//! * [`noise_scale`] — the factor by which the detector's per-frame σ
//!   under- or over-states the scatter of the data, read from the
//!   **second differences** of the normalised residual `z_k = r_k/σ_k`
//!   over runs of consecutive frames: for white noise
//!   `Var(z_{k+1} − 2z_k + z_{k−1}) = 6 s²`, while a smooth misfit (the
//!   very thing a diagnosis looks for) is suppressed by the differencing —
//!   a 50 Hz misfit at 640 fps keeps 23 % of its amplitude, a slow one
//!   almost none. Robust (1.4826·MAD), so outliers and dropped frames do
//!   not inflate it.
//! * [`ljung_box`] — the portmanteau test of residual whiteness,
//!   `Q = n(n+2) Σ_{k=1}^{m} ρ_k²/(n−k)`, χ²(m) under the null that the
//!   residual is white; a misspecified model leaves correlated residuals.

use crate::fit::quantile::chi2_cdf;

/// The noise scale `s` of normalised residuals `z` (NaN = a missing
/// frame, which breaks a run): `σ_true ≈ s σ_detector`. `None` with fewer
/// than 8 usable triples.
pub fn noise_scale(z: &[f64]) -> Option<f64> {
    let d2: Vec<f64> = z
        .windows(3)
        .filter(|w| w.iter().all(|v| v.is_finite()))
        .map(|w| w[2] - 2.0 * w[1] + w[0])
        .collect();
    if d2.len() < 8 {
        return None;
    }
    let med = median(&d2);
    let mad = median(&d2.iter().map(|v| (v - med).abs()).collect::<Vec<_>>());
    Some(1.4826 * mad / 6f64.sqrt())
}

/// Median of the finite values of `v` (NaN when there are none).
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The Ljung–Box test of `z` (finite values, in time order) at `lags`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Whiteness {
    pub q: f64,
    pub lags: usize,
    /// P(χ²(lags) ≥ Q): small = the residual is not white.
    pub p_value: f64,
}

/// Ljung–Box on the finite values of `z` with `lags` lags (clamped to
/// n/4); `None` with fewer than 16 values or no variance.
pub fn ljung_box(z: &[f64], lags: usize) -> Option<Whiteness> {
    let x: Vec<f64> = z.iter().copied().filter(|v| v.is_finite()).collect();
    let n = x.len();
    if n < 16 {
        return None;
    }
    let m = lags.clamp(1, n / 4);
    let mean = x.iter().sum::<f64>() / n as f64;
    let c0: f64 = x.iter().map(|v| (v - mean) * (v - mean)).sum();
    if c0.is_nan() || c0 <= 0.0 {
        return None;
    }
    let mut q = 0.0;
    for k in 1..=m {
        let ck: f64 = (k..n).map(|i| (x[i] - mean) * (x[i - k] - mean)).sum();
        let rho = ck / c0;
        q += rho * rho / (n - k) as f64;
    }
    q *= (n * (n + 2)) as f64;
    Some(Whiteness {
        q,
        lags: m,
        p_value: 1.0 - chi2_cdf(q, m as f64),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn white(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        (0..n).map(|_| sigma * rng.normal()).collect()
    }

    #[test]
    fn the_noise_scale_reads_white_noise_and_ignores_a_slow_misfit() {
        let z = white(400, 2.0, 3);
        let s = noise_scale(&z).unwrap();
        assert!((s / 2.0 - 1.0).abs() < 0.12, "s = {s}");
        // add a slow misfit 5× the noise: s barely moves
        let slow: Vec<f64> = z
            .iter()
            .enumerate()
            .map(|(k, v)| v + 10.0 * (k as f64 / 80.0).sin())
            .collect();
        let s2 = noise_scale(&slow).unwrap();
        assert!((s2 / s - 1.0).abs() < 0.05, "s {s} → {s2}");
        // a missing frame breaks a run instead of making a jump
        let mut gap = z.clone();
        gap[100] = f64::NAN;
        assert!((noise_scale(&gap).unwrap() / s - 1.0).abs() < 0.05);
        assert!(noise_scale(&[1.0; 5]).is_none());
    }

    #[test]
    fn ljung_box_passes_white_noise_and_flags_a_correlated_residual() {
        let mut passed = 0;
        for seed in 0..20 {
            let w = ljung_box(&white(300, 1.0, seed), 20).unwrap();
            if w.p_value > 0.01 {
                passed += 1;
            }
        }
        assert!(passed >= 18, "{passed} of 20 white series passed");
        let z = white(300, 1.0, 99);
        let ar: Vec<f64> = z
            .iter()
            .scan(0.0, |prev, v| {
                *prev = 0.6 * *prev + v;
                Some(*prev)
            })
            .collect();
        assert!(ljung_box(&ar, 20).unwrap().p_value < 1e-6);
        assert!(ljung_box(&[1.0; 10], 5).is_none());
    }
}
