//! Monotone piecewise-cubic Hermite interpolation (Fritsch–Carlson PCHIP),
//! shared by measured rotation profiles and the damping function C(t) (the
//! scene, the solver and the views all evaluate C(t) through this one curve).
//! Outside the sample range the first/last value is held constant.

/// A PCHIP curve borrowing its samples.
pub struct Pchip<'a> {
    x: &'a [f64],
    y: &'a [f64],
}

impl<'a> Pchip<'a> {
    /// `x` strictly increasing, same length as `y` (checked by callers' `validate`).
    pub fn new(x: &'a [f64], y: &'a [f64]) -> Self {
        Self { x, y }
    }

    fn slope(&self, i: usize) -> f64 {
        let (x, y) = (self.x, self.y);
        let n = x.len();
        if n < 2 {
            return 0.0;
        }
        let d = |k: usize| (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
        if i == 0 || i == n - 1 {
            // one-sided three-point end slope, limited (Fritsch–Butland end rule)
            let (k, h0, h1, d0, d1) = if i == 0 {
                if n < 3 {
                    return d(0);
                }
                (0, x[1] - x[0], x[2] - x[1], d(0), d(1))
            } else {
                if n < 3 {
                    return d(n - 2);
                }
                (
                    n - 2,
                    x[n - 1] - x[n - 2],
                    x[n - 2] - x[n - 3],
                    d(n - 2),
                    d(n - 3),
                )
            };
            let _ = k;
            let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
            if s.signum() != d0.signum() {
                0.0
            } else if d0.signum() != d1.signum() && s.abs() > 3.0 * d0.abs() {
                3.0 * d0
            } else {
                s
            }
        } else {
            let (d0, d1) = (d(i - 1), d(i));
            if d0 * d1 <= 0.0 {
                0.0
            } else {
                let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
                (w1 + w2) / (w1 / d0 + w2 / d1)
            }
        }
    }

    fn locate(&self, t: f64) -> Option<usize> {
        let x = self.x;
        if x.len() < 2 || t < x[0] || t > x[x.len() - 1] {
            return None;
        }
        let i = x.partition_point(|&v| v <= t).saturating_sub(1);
        Some(i.min(x.len() - 2))
    }

    /// Value at `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self.locate(t) {
            None => {
                if self.y.is_empty() {
                    0.0
                } else if t < self.x[0] {
                    self.y[0]
                } else {
                    self.y[self.y.len() - 1]
                }
            }
            Some(i) => {
                let h = self.x[i + 1] - self.x[i];
                let s = (t - self.x[i]) / h;
                let (m0, m1) = (self.slope(i), self.slope(i + 1));
                let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
                let h10 = s * (1.0 - s) * (1.0 - s);
                let h01 = s * s * (3.0 - 2.0 * s);
                let h11 = s * s * (s - 1.0);
                h00 * self.y[i] + h10 * h * m0 + h01 * self.y[i + 1] + h11 * h * m1
            }
        }
    }

    /// Derivative at `t` (0 outside the range).
    pub fn derivative(&self, t: f64) -> f64 {
        match self.locate(t) {
            None => 0.0,
            Some(i) => {
                let h = self.x[i + 1] - self.x[i];
                let s = (t - self.x[i]) / h;
                let (m0, m1) = (self.slope(i), self.slope(i + 1));
                let d00 = 6.0 * s * s - 6.0 * s;
                let d10 = 3.0 * s * s - 4.0 * s + 1.0;
                let d01 = -d00;
                let d11 = 3.0 * s * s - 2.0 * s;
                (d00 * self.y[i] + d01 * self.y[i + 1]) / h + d10 * m0 + d11 * m1
            }
        }
    }

    /// `∫_a^b value(t) dt` (values held constant outside the range).
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        if b <= a || self.x.is_empty() {
            return 0.0;
        }
        // the knots inside (a, b): a slice of the increasing knots
        let from = self.x.partition_point(|&v| v <= a);
        let to = self.x.partition_point(|&v| v < b).max(from);
        let mut cuts = Vec::with_capacity(to - from + 2);
        cuts.push(a);
        cuts.extend_from_slice(&self.x[from..to]);
        cuts.push(b);
        // 3-point Gauss–Legendre on [0, 1]: exact for the cubic pieces
        let d = 0.5 * (0.6f64).sqrt();
        let (gx, gw) = (
            [0.5 - d, 0.5, 0.5 + d],
            [5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0],
        );
        let mut s = 0.0;
        for w in cuts.windows(2) {
            let h = w[1] - w[0];
            for (x, wt) in gx.iter().zip(&gw) {
                s += wt * h * self.value(w[0] + x * h);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pchip_is_monotone_and_reproduces_lines() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 2.0, 4.0, 6.0];
        let p = Pchip::new(&x, &y);
        assert!((p.value(1.5) - 3.0).abs() < 1e-14);
        assert!((p.derivative(2.5) - 2.0).abs() < 1e-14);
        assert!((p.integral(0.0, 3.0) - 9.0).abs() < 1e-12);
        let y2 = [0.0, 0.0, 1.0, 1.0];
        let q = Pchip::new(&x, &y2);
        let mut last = -1.0;
        for k in 0..=300 {
            let v = q.value(k as f64 * 0.01);
            assert!(v >= last - 1e-15 && (-1e-15..=1.0 + 1e-15).contains(&v));
            last = v;
        }
    }
}
