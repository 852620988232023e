//! Conic surfaces of revolution seen in the section: the corneal and lens surfaces.
//!
//! In the local frame of a surface, `r` is the distance from the optical axis
//! and the sag `s(r)` is measured from the vertex along the axis, into the eye
//! (−y of the eye frame):
//!
//! ```text
//! r² = 2 R s − (1 + Q) s²        s(r) = r² / (R (1 + √(1 − (1+Q) r²/R²)))
//! ```
//!
//! with apical radius `R` and conic constant `Q` (0 sphere, −1 < Q < 0 prolate
//! ellipse, Q > 0 oblate ellipse, Q = −1 parabola, Q < −1 hyperbola). The sign
//! convention of [`ConicSurface::radius_m`] is the optical one for light going
//! into the eye (−y): positive when the centre of curvature lies behind the
//! vertex (cornea, anterior lens), negative when it lies in front (posterior lens).
//! In the eye frame a point of the surface is `(r, y_vertex − s(r))`.

use nalgebra::{Point2, Vector2};
use serde::Serialize;

/// A conic surface prescription, as the optics engineer needs it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ConicSurface {
    /// Vertex position on the optical axis, eye frame y (m).
    pub vertex_y_m: f64,
    /// Apical radius of curvature with sign (m); see the module doc.
    pub radius_m: f64,
    /// Conic constant Q (dimensionless).
    pub conic_constant: f64,
    /// Half-width of the used part of the surface (m).
    pub semi_diameter_m: f64,
}

/// How a conic is parametrised: by `r` directly, or by the eccentric angle of
/// the ellipse when the surface runs close to its widest point (where `ds/dr`
/// blows up and `r` would be a poor parameter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ConicParam {
    Radial,
    /// `r = a_r sin φ`, `s = 2 a_s sin²(φ/2)`, `a_r = |R|/√k`, `a_s = |R|/k`, `k = 1 + Q > 0`.
    EllipseAngle {
        a_r: f64,
        a_s: f64,
    },
}

impl ConicSurface {
    /// `1 + Q`.
    pub fn k(&self) -> f64 {
        1.0 + self.conic_constant
    }

    /// Sag magnitude (along the axis, always ≥ 0 near the vertex) at distance `r`
    /// from the axis, or `None` where the conic does not reach that far.
    pub fn sag_m(&self, r: f64) -> Option<f64> {
        let rr = self.radius_m.abs();
        let disc = 1.0 - self.k() * r * r / (rr * rr);
        if disc < 0.0 {
            return None;
        }
        Some(r * r / (rr * (1.0 + disc.sqrt())))
    }

    /// `+1` when the surface curves towards −y away from its vertex.
    fn sign(&self) -> f64 {
        self.radius_m.signum()
    }

    /// Largest `r` the conic reaches (infinite for parabolas and hyperbolas).
    pub fn max_r_m(&self) -> f64 {
        if self.k() > 0.0 {
            self.radius_m.abs() / self.k().sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// Conic constant of the surface of apical radius `radius` (magnitude) that
    /// passes through the point at distance `r` from the axis and sag `s`;
    /// `None` when the point would lie beyond the widest point of an ellipse
    /// (the surface could not be a graph over `r` up to there).
    pub fn solve_conic_constant(radius: f64, r: f64, s: f64) -> Option<f64> {
        if !(radius > 0.0 && r > 0.0 && s > 0.0) || s > r * r / radius {
            return None;
        }
        Some((2.0 * radius * s - r * r) / (s * s) - 1.0)
    }

    pub(crate) fn param_kind(&self) -> ConicParam {
        let k = self.k();
        let rr = self.radius_m.abs();
        if k > 0.0 && k * self.semi_diameter_m.powi(2) / (rr * rr) > 0.25 {
            ConicParam::EllipseAngle {
                a_r: rr / k.sqrt(),
                a_s: rr / k,
            }
        } else {
            ConicParam::Radial
        }
    }

    /// Parameter of the point at signed distance `x` from the axis.
    pub(crate) fn param_of_x(&self, x: f64) -> f64 {
        match self.param_kind() {
            ConicParam::Radial => x,
            ConicParam::EllipseAngle { a_r, .. } => (x / a_r).clamp(-1.0, 1.0).asin(),
        }
    }

    /// Point (eye frame) at parameter `t` (signed: negative on the −x side).
    pub(crate) fn point(&self, t: f64) -> Point2<f64> {
        let (x, s) = match self.param_kind() {
            ConicParam::Radial => (t, self.sag_m(t.abs()).unwrap_or(f64::NAN)),
            ConicParam::EllipseAngle { a_r, a_s } => {
                let h = (0.5 * t).sin();
                (a_r * t.sin(), 2.0 * a_s * h * h)
            }
        };
        Point2::new(x, self.vertex_y_m - self.sign() * s)
    }

    /// Derivative of [`Self::point`] with respect to `t`.
    pub(crate) fn tangent(&self, t: f64) -> Vector2<f64> {
        match self.param_kind() {
            ConicParam::Radial => {
                let s = self.sag_m(t.abs()).unwrap_or(f64::NAN);
                // From r² = 2Rs − k s²: ds/dr = r / (R − k s).
                let ds = t / (self.radius_m.abs() - self.k() * s);
                Vector2::new(1.0, -self.sign() * ds)
            }
            ConicParam::EllipseAngle { a_r, a_s } => {
                Vector2::new(a_r * t.cos(), -self.sign() * a_s * t.sin())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solved_conic_passes_through_the_target_point() {
        for &(radius, r, s) in &[
            (8e-3, 5e-3, 3e-3),
            (5.5e-3, 5e-3, 4.4e-3),
            (8e-3, 5e-3, 1.0e-3),
        ] {
            let q = ConicSurface::solve_conic_constant(radius, r, s).unwrap();
            let c = ConicSurface {
                vertex_y_m: 1e-3,
                radius_m: radius,
                conic_constant: q,
                semi_diameter_m: r,
            };
            assert!((c.sag_m(r).unwrap() - s).abs() < 1e-15, "{radius} {r} {s}");
            let t = c.param_of_x(r);
            let p = c.point(t);
            assert!((p.x - r).abs() < 1e-15 && (p.y - (1e-3 - s)).abs() < 1e-15);
            // The tangent matches a finite difference.
            let dt = 1e-7 * t.abs().max(1e-3);
            let fd = (c.point(t - dt) - c.point(t - 2.0 * dt)) / dt;
            let an = c.tangent(t - 1.5 * dt);
            assert!((fd - an).norm() < 1e-5 * an.norm());
        }
        // Beyond the widest point of the ellipse: refused.
        assert!(ConicSurface::solve_conic_constant(8e-3, 5e-3, 3.2e-3).is_none());
    }

    #[test]
    fn negative_radius_curves_forwards() {
        let c = ConicSurface {
            vertex_y_m: 0.0,
            radius_m: -5e-3,
            conic_constant: 0.0,
            semi_diameter_m: 3e-3,
        };
        assert!(c.point(c.param_of_x(3e-3)).y > 0.0);
        // Sphere: sag = R − √(R² − r²).
        let s = c.sag_m(3e-3).unwrap();
        assert!((s - (5e-3 - (25e-6f64 - 9e-6).sqrt())).abs() < 1e-16);
    }
}
