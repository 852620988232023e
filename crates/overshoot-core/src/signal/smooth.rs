//! Local-quadratic kernel smoother (a LOESS with a Gaussian kernel).
//!
//! ŷ(t) = a where (a, b, c) minimise Σᵢ wᵢ (yᵢ − a − b(tᵢ − t) − c(tᵢ − t)²)²,
//! wᵢ = exp(−½((tᵢ − t)/h)²) over |tᵢ − t| ≤ 3h and finite yᵢ. Quadratic
//! local fits keep peaks unflattened to first order (bias O(h⁴ y⁗) instead of
//! O(h² y″) for a moving average). Missing samples are simply absent; where
//! fewer than 4 samples carry weight, ŷ is NaN. h = 0 returns the data.

use super::trace::Trace;
use nalgebra::{Matrix3, Vector3};

/// Smoothed value at `t` from the trace, bandwidth `h_s`.
pub fn smooth_at(tr: &Trace, t: f64, h_s: f64) -> f64 {
    let reach = 3.0 * h_s;
    let lo = tr.t_s.partition_point(|&x| x < t - reach);
    let hi = tr.t_s.partition_point(|&x| x <= t + reach);
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    let mut n = 0;
    for i in lo..hi {
        let y = tr.value_mm[i];
        if !y.is_finite() {
            continue;
        }
        let u = (tr.t_s[i] - t) / h_s;
        let w = (-0.5 * u * u).exp();
        let v = Vector3::new(1.0, u, u * u);
        a += v * v.transpose() * w;
        b += v * (w * y);
        n += 1;
    }
    if n < 4 {
        return f64::NAN;
    }
    a.lu().solve(&b).map(|s| s[0]).unwrap_or(f64::NAN)
}

/// Smoothed trace at the sample times (NaN where not enough support).
pub fn smooth_trace(tr: &Trace, h_s: f64) -> Trace {
    if h_s <= 0.0 {
        return tr.clone();
    }
    Trace {
        t_s: tr.t_s.clone(),
        value_mm: tr.t_s.iter().map(|&t| smooth_at(tr, t, h_s)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_is_reproduced_exactly_even_with_gaps() {
        let mut v: Vec<f64> = (0..50)
            .map(|i| {
                let t = i as f64 * 0.01;
                1.0 + 2.0 * t - 3.0 * t * t
            })
            .collect();
        v[20] = f64::NAN;
        v[21] = f64::NAN;
        let tr = Trace::uniform(0.0, 0.01, v);
        let s = smooth_trace(&tr, 0.03);
        for (i, y) in s.value_mm.iter().enumerate() {
            let t = i as f64 * 0.01;
            assert!((y - (1.0 + 2.0 * t - 3.0 * t * t)).abs() < 1e-9, "{i}: {y}");
        }
    }
}
