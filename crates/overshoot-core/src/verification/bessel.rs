//! Bessel functions of the first kind for the spin-up reference solution.
//!
//! `J_n(x) = (1/2π) ∫_0^{2π} cos(nτ − x sin τ) dτ`, evaluated with the
//! trapezoidal rule, which converges geometrically for this periodic,
//! entire integrand once the number of points exceeds `|x| + n` by a margin.

/// `J_n(x)` for integer order `n ≥ 0`.
pub fn bessel_j(n: u32, x: f64) -> f64 {
    let m = 2 * (x.abs().ceil() as usize + n as usize) + 64;
    let h = std::f64::consts::TAU / m as f64;
    let s: f64 = (0..m)
        .map(|k| {
            let tau = k as f64 * h;
            (f64::from(n) * tau - x * tau.sin()).cos()
        })
        .sum();
    s / m as f64
}

/// The `k`-th positive zero of `J_1` (k = 1, 2, ...), McMahon start + Newton.
pub fn bessel_j1_zero(k: usize) -> f64 {
    let b = (k as f64 + 0.25) * std::f64::consts::PI;
    let mut x = b - 3.0 / (8.0 * b);
    for _ in 0..50 {
        let j1 = bessel_j(1, x);
        let dj1 = bessel_j(0, x) - j1 / x;
        let dx = j1 / dj1;
        x -= dx;
        if dx.abs() < 1e-14 * x {
            break;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // Abramowitz & Stegun tables
        assert!((bessel_j(0, 1.0) - 0.765_197_686_557_966_6).abs() < 1e-14);
        assert!((bessel_j(1, 2.5) - 0.497_094_102_464_274_2).abs() < 1e-14);
        assert!((bessel_j1_zero(1) - 3.831_705_970_207_512).abs() < 1e-12);
        assert!((bessel_j1_zero(3) - 10.173_468_135_062_722).abs() < 1e-11);
    }
}
