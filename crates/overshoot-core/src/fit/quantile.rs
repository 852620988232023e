//! χ² and Student-t distribution functions and quantiles for the intervals.
//!
//! - `ln Γ(x)`: Lanczos approximation (g = 7, 9 terms), |rel. error| < 1e-14.
//! - Regularised lower incomplete gamma `P(a, x)`: power series
//!   `P = x^a e^{−x} / Γ(a+1) · Σ_k x^k / ((a+1)…(a+k))` for `x < a + 1`, else
//!   `1 − Q` with `Q` from the Legendre continued fraction (modified Lentz).
//! - Regularised incomplete beta `I_x(a, b)`: its continued fraction
//!   (modified Lentz), with `I_x(a,b) = 1 − I_{1−x}(b,a)` for `x > (a+1)/(a+b+2)`.
//! - χ²_k CDF `= P(k/2, x/2)`; Student-t_ν CDF for `t > 0`
//!   `= 1 − ½ I_{ν/(ν+t²)}(ν/2, ½)`.
//! - Quantiles: bisection on the CDF to 1e-13 relative (monotone, safe; the
//!   fit calls them a handful of times).
//!
//! Checked against tabulated values in the tests.

/// `ln Γ(x)` for `x > 0`.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1−x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

const TINY: f64 = 1e-300;
const EPS: f64 = 1e-15;

/// Regularised lower incomplete gamma `P(a, x)`, `a > 0`, `x ≥ 0`.
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let prefactor = (a * x.ln() - x - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * EPS {
                break;
            }
        }
        (sum * prefactor).min(1.0)
    } else {
        // Q(a,x) = prefactor / (x+1−a− 1·(1−a)/(x+3−a− 2·(2−a)/(x+5−a− ...)))
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < EPS {
                break;
            }
        }
        (1.0 - prefactor * h).max(0.0)
    }
}

/// Continued fraction of the incomplete beta (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for aa in [
            m * (b - m) * x / ((qam + m2) * (a + m2)),
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
        ] {
            d = 1.0 + aa * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + aa / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        // Convergence on the last pair's factor.
        if (d * c - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// Regularised incomplete beta `I_x(a, b)`, `a, b > 0`, `0 ≤ x ≤ 1`.
pub fn beta_i(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// CDF of χ² with `k` degrees of freedom.
pub fn chi2_cdf(x: f64, k: f64) -> f64 {
    gamma_p(0.5 * k, 0.5 * x)
}

/// CDF of Student's t with `nu` degrees of freedom.
pub fn student_t_cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * beta_i(0.5 * nu, 0.5, nu / (nu + t * t));
    if t > 0.0 { 1.0 - tail } else { tail }
}

/// `x` with `cdf(x) = p` by bisection on `[lo, hi]` (expanded until it brackets).
fn invert(cdf: impl Fn(f64) -> f64, p: f64, mut lo: f64, mut hi: f64) -> f64 {
    while cdf(hi) < p {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi.abs().max(1e-300) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Quantile of χ²_k: `x` with `P(χ²_k ≤ x) = p`, `0 < p < 1`.
pub fn chi2_quantile(p: f64, k: f64) -> f64 {
    invert(|x| chi2_cdf(x, k), p, 0.0, k.max(1.0) * 4.0 + 10.0)
}

/// Quantile of Student-t_ν for `0.5 ≤ p < 1` (the two-sided critical value at `2p − 1`).
/// An infinite `nu` gives the normal quantile.
pub fn student_t_quantile(p: f64, nu: f64) -> f64 {
    if nu.is_infinite() {
        // t² ~ χ²_1 as ν → ∞: z_p = sqrt(χ²_{1}(2p − 1)).
        return chi2_quantile(2.0 * p - 1.0, 1.0).sqrt();
    }
    invert(|t| student_t_cdf(t, nu), p, 0.0, 10.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn ln_gamma_matches_factorials() {
        assert!(rel(ln_gamma(10.0), 362_880f64.ln()) < 1e-14);
        assert!(rel(ln_gamma(0.5), std::f64::consts::PI.sqrt().ln()) < 1e-13);
        assert!(ln_gamma(1.0).abs() < 1e-14 && ln_gamma(2.0).abs() < 1e-14);
    }

    #[test]
    fn chi2_quantiles_match_tables() {
        // (p, k, tabulated quantile), e.g. NIST/SEMATECH e-Handbook table 1.3.6.7.4.
        for (p, k, q) in [
            (0.95, 1.0, 3.841_458_820_694_124),
            (0.95, 2.0, 5.991_464_547_107_979),
            (0.99, 1.0, 6.634_896_601_021_214),
            (0.95, 10.0, 18.307_038_053_275_146),
            (0.05, 10.0, 3.940_299_136_119_254),
            (0.95, 100.0, 124.342_113_404_412_4),
            (0.6826894921370859, 1.0, 1.0),
        ] {
            let got = chi2_quantile(p, k);
            assert!(rel(got, q) < 1e-9, "χ²({p}, {k}) = {got}, table {q}");
        }
    }

    #[test]
    fn student_t_quantiles_match_tables() {
        for (p, nu, q) in [
            (0.975, 1.0, 12.706_204_736_174_7),
            (0.975, 2.0, 4.302_652_729_749_464),
            (0.975, 5.0, 2.570_581_835_636_314),
            (0.975, 10.0, 2.228_138_851_986_273),
            (0.975, 30.0, 2.042_272_456_301_238),
            (0.995, 20.0, 2.845_339_709_777_6),
            // ν = 1000: Cornish–Fisher series to 1/ν⁴ (R: qt(0.975, 1000) = 1.962339).
            (0.975, 1000.0, 1.962_339_080_826_4),
            (0.975, f64::INFINITY, 1.959_963_984_540_054),
        ] {
            let got = student_t_quantile(p, nu);
            assert!(rel(got, q) < 1e-9, "t({p}, {nu}) = {got}, table {q}");
        }
        assert!((student_t_cdf(0.0, 7.0) - 0.5).abs() < 1e-15);
        assert!((student_t_cdf(-2.0, 4.0) + student_t_cdf(2.0, 4.0) - 1.0).abs() < 1e-14);
    }
}
