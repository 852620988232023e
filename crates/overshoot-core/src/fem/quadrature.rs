//! Quadrature rules on the reference triangle and on the unit interval.
//!
//! Triangle rules integrate `∫_T̂ f dξ dη ≈ Σ_q w_q f(ξ_q, η_q)` with
//! `Σ_q w_q = 1/2`. The 7-point rule (Radon) is exact for polynomials of
//! degree 5, enough for P2 mass matrices (degree 4) and for error norms of
//! P2 solutions against smooth exact fields.

/// A quadrature rule on the reference triangle.
#[derive(Clone, Debug)]
pub struct TriQuadrature {
    /// Points `(ξ, η)` in the reference triangle.
    pub points: Vec<[f64; 2]>,
    /// Weights; they sum to 1/2 (the reference area).
    pub weights: Vec<f64>,
}

impl TriQuadrature {
    /// 3-point rule, exact for degree 2.
    pub fn degree2() -> Self {
        let a = 1.0 / 6.0;
        let b = 2.0 / 3.0;
        Self {
            points: vec![[a, a], [b, a], [a, b]],
            weights: vec![1.0 / 6.0; 3],
        }
    }

    /// 7-point rule, exact for degree 5.
    pub fn degree5() -> Self {
        let s15 = 15f64.sqrt();
        let b1 = (6.0 - s15) / 21.0;
        let a1 = 1.0 - 2.0 * b1;
        let b2 = (6.0 + s15) / 21.0;
        let a2 = 1.0 - 2.0 * b2;
        let w0 = 9.0 / 80.0;
        let w1 = (155.0 - s15) / 2400.0;
        let w2 = (155.0 + s15) / 2400.0;
        Self {
            points: vec![
                [1.0 / 3.0, 1.0 / 3.0],
                [b1, b1],
                [a1, b1],
                [b1, a1],
                [b2, b2],
                [a2, b2],
                [b2, a2],
            ],
            weights: vec![w0, w1, w1, w1, w2, w2, w2],
        }
    }
}

/// Gauss–Legendre points and weights on `[0, 1]` (weights sum to 1), `n` in 1..=4.
pub fn gauss_legendre_unit(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (x, w): (Vec<f64>, Vec<f64>) = match n {
        0 | 1 => (vec![0.0], vec![2.0]),
        2 => {
            let a = 1.0 / 3f64.sqrt();
            (vec![-a, a], vec![1.0, 1.0])
        }
        3 => {
            let a = (0.6f64).sqrt();
            (vec![-a, 0.0, a], vec![5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0])
        }
        _ => {
            let r = (6.0 / 5.0f64).sqrt() * 2.0;
            let a = ((3.0 - r) / 7.0).sqrt();
            let b = ((3.0 + r) / 7.0).sqrt();
            let wa = (18.0 + 30f64.sqrt()) / 36.0;
            let wb = (18.0 - 30f64.sqrt()) / 36.0;
            (vec![-b, -a, a, b], vec![wb, wa, wa, wb])
        }
    };
    (
        x.iter().map(|v| 0.5 * (v + 1.0)).collect(),
        w.iter().map(|v| 0.5 * v).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(q: &TriQuadrature, p: i32, r: i32) -> f64 {
        q.points
            .iter()
            .zip(&q.weights)
            .map(|(x, w)| w * x[0].powi(p) * x[1].powi(r))
            .sum()
    }

    fn factorial(n: i32) -> f64 {
        (1..=n).map(f64::from).product()
    }

    /// ∫_T̂ ξ^p η^r = p! r! / (p + r + 2)!
    #[test]
    fn triangle_rules_are_exact_to_their_degree() {
        for (q, deg) in [(TriQuadrature::degree2(), 2), (TriQuadrature::degree5(), 5)] {
            for p in 0..=deg {
                for r in 0..=(deg - p) {
                    let exact = factorial(p) * factorial(r) / factorial(p + r + 2);
                    let got = integrate(&q, p, r);
                    assert!(
                        (got - exact).abs() < 1e-14,
                        "deg {deg} p {p} r {r}: {got} vs {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn gauss_legendre_exact_to_degree_2n_minus_1() {
        for n in 1..=4 {
            let (x, w) = gauss_legendre_unit(n);
            for k in 0..(2 * n as i32) {
                let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
                assert!((got - 1.0 / f64::from(k + 1)).abs() < 1e-14);
            }
        }
    }
}
