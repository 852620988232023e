//! Boundary curves of the section: straight segments, circular arcs and conic
//! arcs, each with exact evaluation, tangent, length and the Green's-theorem
//! area contribution `½∫(x dy − y dx)` used for exact region areas.

use super::conic::ConicSurface;
use nalgebra::{Point2, Vector2};

/// The shape of one curve, parametrised by `t` from `t0` to `t1`.
#[derive(Clone, Debug, PartialEq)]
pub enum CurveShape {
    Segment {
        a: Point2<f64>,
        b: Point2<f64>,
    },
    /// Circle about `center`; `t` is the polar angle (rad), counter-clockwise.
    Arc {
        center: Point2<f64>,
        radius_m: f64,
        t0: f64,
        t1: f64,
    },
    /// A piece of a conic surface; `t` as in `ConicSurface::point`.
    Conic {
        surface: ConicSurface,
        t0: f64,
        t1: f64,
    },
}

impl CurveShape {
    pub fn t_range(&self) -> (f64, f64) {
        match *self {
            CurveShape::Segment { .. } => (0.0, 1.0),
            CurveShape::Arc { t0, t1, .. } | CurveShape::Conic { t0, t1, .. } => (t0, t1),
        }
    }

    pub fn point(&self, t: f64) -> Point2<f64> {
        match self {
            CurveShape::Segment { a, b } => a + (b - a) * t,
            CurveShape::Arc {
                center, radius_m, ..
            } => center + Vector2::new(t.cos(), t.sin()) * *radius_m,
            CurveShape::Conic { surface, .. } => surface.point(t),
        }
    }

    pub fn tangent(&self, t: f64) -> Vector2<f64> {
        match self {
            CurveShape::Segment { a, b } => b - a,
            CurveShape::Arc { radius_m, .. } => Vector2::new(-t.sin(), t.cos()) * *radius_m,
            CurveShape::Conic { surface, .. } => surface.tangent(t),
        }
    }

    /// `∫ f(t) dt` over `[ta, tb]` by composite 8-point Gauss–Legendre on 32 panels
    /// (the integrands here are smooth: error far below 1e-12 relative).
    fn integrate(&self, ta: f64, tb: f64, f: impl Fn(f64) -> f64) -> f64 {
        const X: [f64; 4] = [
            0.1834346424956498,
            0.525532409916329,
            0.7966664774136267,
            0.9602898564975362,
        ];
        const W: [f64; 4] = [
            0.362683783378362,
            0.3137066458778873,
            0.2223810344533745,
            0.1012285362903763,
        ];
        let panels = 32;
        let h = (tb - ta) / panels as f64;
        let mut sum = 0.0;
        for p in 0..panels {
            let mid = ta + (p as f64 + 0.5) * h;
            for i in 0..4 {
                let d = 0.5 * h * X[i];
                sum += W[i] * (f(mid - d) + f(mid + d));
            }
        }
        sum * 0.5 * h
    }

    /// Arc length between parameters `ta` and `tb` (signed like `tb − ta`).
    pub fn length_between(&self, ta: f64, tb: f64) -> f64 {
        match self {
            CurveShape::Segment { a, b } => (b - a).norm() * (tb - ta),
            CurveShape::Arc { radius_m, .. } => radius_m * (tb - ta),
            CurveShape::Conic { .. } => self.integrate(ta, tb, |t| self.tangent(t).norm()),
        }
    }

    pub fn length_m(&self) -> f64 {
        let (t0, t1) = self.t_range();
        self.length_between(t0, t1).abs()
    }

    /// `½ ∫ (x dy − y dx)` along the curve from `t0` to `t1`.
    pub fn area_contribution_m2(&self) -> f64 {
        match self {
            CurveShape::Segment { a, b } => 0.5 * (a.x * b.y - a.y * b.x),
            CurveShape::Arc {
                center,
                radius_m: r,
                t0,
                t1,
            } => {
                0.5 * (r * r * (t1 - t0) + center.x * r * (t1.sin() - t0.sin())
                    - center.y * r * (t1.cos() - t0.cos()))
            }
            CurveShape::Conic { t0, t1, .. } => {
                0.5 * self.integrate(*t0, *t1, |t| {
                    let p = self.point(t);
                    let d = self.tangent(t);
                    p.x * d.y - p.y * d.x
                })
            }
        }
    }

    /// The same piece restricted to `[ta, tb]` (segments: the sub-segment).
    pub fn sub(&self, ta: f64, tb: f64) -> CurveShape {
        match self {
            CurveShape::Segment { .. } => CurveShape::Segment {
                a: self.point(ta),
                b: self.point(tb),
            },
            CurveShape::Arc {
                center, radius_m, ..
            } => CurveShape::Arc {
                center: *center,
                radius_m: *radius_m,
                t0: ta,
                t1: tb,
            },
            CurveShape::Conic { surface, .. } => CurveShape::Conic {
                surface: *surface,
                t0: ta,
                t1: tb,
            },
        }
    }

    /// Parameters in `[ta, tb]` where the curve crosses the line through `p`
    /// with direction `d` (found by sampling and bisection).
    pub fn line_crossings(&self, ta: f64, tb: f64, p: Point2<f64>, d: Vector2<f64>) -> Vec<f64> {
        let side = |t: f64| d.perp(&(self.point(t) - p));
        let n = 2000;
        let mut out = Vec::new();
        let mut t_prev = ta;
        let mut f_prev = side(ta);
        for i in 1..=n {
            let t = ta + (tb - ta) * i as f64 / n as f64;
            let f = side(t);
            if f_prev == 0.0 {
                out.push(t_prev);
            } else if f_prev * f < 0.0 {
                let (mut lo, mut hi, mut flo) = (t_prev, t, f_prev);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    let fm = side(mid);
                    if fm * flo <= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                        flo = fm;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
            t_prev = t;
            f_prev = f;
        }
        if f_prev == 0.0 {
            out.push(tb);
        }
        out
    }

    /// Parameter at arc length `s` from `ta` towards `tb`; `None` if the piece is shorter.
    pub fn param_at_length(&self, ta: f64, tb: f64, s: f64) -> Option<f64> {
        if self.length_between(ta, tb).abs() < s {
            return None;
        }
        let (mut lo, mut hi) = (ta, tb);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.length_between(ta, mid).abs() < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_area_and_length_are_exact() {
        let c = CurveShape::Arc {
            center: Point2::new(1.0, 2.0),
            radius_m: 3.0,
            t0: 0.0,
            t1: std::f64::consts::TAU,
        };
        assert!((c.area_contribution_m2() - 9.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((c.length_m() - 6.0 * std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn conic_sphere_cap_area_matches_closed_form() {
        // Spherical cap of radius 8 between r = ±5, closed by its chord.
        let s = ConicSurface {
            vertex_y_m: 0.0,
            radius_m: 8.0,
            conic_constant: 0.0,
            semi_diameter_m: 5.0,
        };
        let (ta, tb) = (s.param_of_x(5.0), s.param_of_x(-5.0));
        let arc = CurveShape::Conic {
            surface: s,
            t0: ta,
            t1: tb,
        };
        let chord = CurveShape::Segment {
            a: arc.point(tb),
            b: arc.point(ta),
        };
        let area = arc.area_contribution_m2() + chord.area_contribution_m2();
        let theta = (5.0f64 / 8.0).asin();
        let exact = 0.5 * 64.0 * (2.0 * theta - (2.0 * theta).sin());
        assert!((area - exact).abs() < 1e-12 * exact, "{area} vs {exact}");
        // Arc length of the cap: 2Rθ.
        assert!((arc.length_m() - 16.0 * theta).abs() < 1e-12);
    }

    #[test]
    fn finds_line_crossings_and_lengths() {
        let c = CurveShape::Arc {
            center: Point2::origin(),
            radius_m: 1.0,
            t0: -1.0,
            t1: 2.0,
        };
        let ts = c.line_crossings(-1.0, 2.0, Point2::new(0.5, 0.0), Vector2::new(0.0, 1.0));
        assert_eq!(ts.len(), 1);
        assert!((ts[0] - (0.5f64).acos()).abs() < 1e-12);
        let t = c.param_at_length(0.0, 2.0, 1.0).unwrap();
        assert!((t - 1.0).abs() < 1e-12);
        assert!(c.param_at_length(0.0, 2.0, 5.0).is_none());
    }
}
