//! Second-order jets: a value with its exact gradient and Hessian in two
//! variables, carried through `+ − ×` and `sin`/`cos`. Manufactured
//! solutions use them to get exact body forces (Δu, ∇∇·u, ∇p) without
//! hand-derived formulas.

use std::ops::{Add, Mul, Neg, Sub};

/// `f`, `∇f`, `∇∇f` at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    pub v: f64,
    pub g: [f64; 2],
    pub h: [[f64; 2]; 2],
}

impl Jet {
    pub fn constant(v: f64) -> Self {
        Self {
            v,
            g: [0.0; 2],
            h: [[0.0; 2]; 2],
        }
    }

    /// The coordinate `x_k` (k = 0 or 1) at the point `p`.
    pub fn coordinate(p: [f64; 2], k: usize) -> Self {
        let mut g = [0.0; 2];
        g[k] = 1.0;
        Self {
            v: p[k],
            g,
            h: [[0.0; 2]; 2],
        }
    }

    /// `φ(self)` from `φ, φ', φ''` at `self.v`.
    fn chain(self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut h = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                h[i][j] = f1 * self.h[i][j] + f2 * self.g[i] * self.g[j];
            }
        }
        Self {
            v: f0,
            g: [f1 * self.g[0], f1 * self.g[1]],
            h,
        }
    }

    pub fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }

    pub fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }

    /// Laplacian.
    pub fn laplacian(&self) -> f64 {
        self.h[0][0] + self.h[1][1]
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        let mut h = self.h;
        for i in 0..2 {
            for j in 0..2 {
                h[i][j] += o.h[i][j];
            }
        }
        Jet {
            v: self.v + o.v,
            g: [self.g[0] + o.g[0], self.g[1] + o.g[1]],
            h,
        }
    }
}

impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self * -1.0
    }
}

impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        self + (-o)
    }
}

impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        let mut h = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                h[i][j] = self.v * o.h[i][j]
                    + o.v * self.h[i][j]
                    + self.g[i] * o.g[j]
                    + self.g[j] * o.g[i];
            }
        }
        Jet {
            v: self.v * o.v,
            g: [
                self.v * o.g[0] + o.v * self.g[0],
                self.v * o.g[1] + o.v * self.g[1],
            ],
            h,
        }
    }
}

impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, k: f64) -> Jet {
        Jet {
            v: k * self.v,
            g: [k * self.g[0], k * self.g[1]],
            h: [
                [k * self.h[0][0], k * self.h[0][1]],
                [k * self.h[1][0], k * self.h[1][1]],
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jets_match_hand_derivatives() {
        // f = x² sin(3y): f_x = 2x sin3y, f_y = 3x² cos3y, f_xy = 6x cos3y, f_yy = −9x² sin3y
        let p = [0.7, -0.4];
        let (x, y) = (Jet::coordinate(p, 0), Jet::coordinate(p, 1));
        let f = x * x * (y * 3.0).sin();
        let (s, c) = (3.0 * p[1]).sin_cos();
        let want = [
            p[0] * p[0] * s,
            2.0 * p[0] * s,
            3.0 * p[0] * p[0] * c,
            2.0 * s,
            6.0 * p[0] * c,
            -9.0 * p[0] * p[0] * s,
        ];
        let got = [f.v, f.g[0], f.g[1], f.h[0][0], f.h[0][1], f.h[1][1]];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-14, "{got:?} vs {want:?}");
        }
        assert_eq!(f.h[0][1], f.h[1][0]);
        let g = (x - Jet::constant(1.0)).cos();
        assert!((g.h[0][0] + (p[0] - 1.0).cos()).abs() < 1e-15);
    }
}
