//! A conic of revolution placed anywhere in space: exact ray intersection and
//! surface normal.
//!
//! With vertex `V`, unit axis `a` (pointing into the eye, the `t` direction),
//! curvature `c = 1/R` and conic constant `k`, a point `p` with
//! `t = (p − V)·a` and `r² = |p − V|² − t²` lies on the surface when
//!
//! ```text
//! F(p) = c (|p − V|² + k t²) − 2 t = 0          (⇔ c (r² + (1+k) t²) = 2 t)
//! ```
//!
//! For a ray `p = o + s d` (|d| = 1) this is `A s² + B s + C = 0` with
//! `w = o − V`, `t_w = w·a`, `t_d = d·a`:
//! `A = c (1 + k t_d²)`, `B = 2 c (w·d + k t_w t_d) − 2 t_d`,
//! `C = c (|w|² + k t_w²) − 2 t_w`.
//! The surface is the sheet through the vertex (`c (1+k) t ≤ 1`) within the
//! clear semi-diameter; the first root `s > 0` on it is the hit. The normal is
//! `∇F/2 = c (p − V) + (c k t − 1) a`, which points to the front (−a) at the vertex.

use nalgebra::Vector3;

pub type Vec3 = Vector3<f64>;

/// Roots closer than this (m) to the ray origin are ignored (the surface just left).
const MIN_DISTANCE_M: f64 = 1e-12;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedConic {
    /// Vertex, m.
    pub vertex: Vec3,
    /// Unit axis pointing into the eye.
    pub axis: Vec3,
    /// Apical curvature, 1/m (0 for a plane).
    pub curvature: f64,
    /// Conic constant.
    pub conic: f64,
    /// Clear semi-diameter, m.
    pub semi_diameter: f64,
}

impl PlacedConic {
    /// First intersection of the ray `origin + s·dir` (unit `dir`) with the
    /// surface, as the distance `s` and the point; `None` if it misses.
    #[inline]
    pub fn intersect(&self, origin: &Vec3, dir: &Vec3) -> Option<(f64, Vec3)> {
        let (c, k) = (self.curvature, self.conic);
        let w = origin - self.vertex;
        let tw = w.dot(&self.axis);
        let td = dir.dot(&self.axis);
        let a = c * (1.0 + k * td * td);
        let b = 2.0 * c * (w.dot(dir) + k * tw * td) - 2.0 * td;
        let cc = c * (w.norm_squared() + k * tw * tw) - 2.0 * tw;
        let mut roots = [f64::NAN; 2];
        if a.abs() < 1e-12 * b.abs().max(f64::MIN_POSITIVE) {
            // Plane, or a ray parallel to a paraboloid's axis: linear equation.
            if b == 0.0 {
                return None;
            }
            roots[0] = -cc / b;
        } else {
            let disc = b * b - 4.0 * a * cc;
            if disc < 0.0 {
                return None;
            }
            // Cancellation-free pair of roots.
            let q = -0.5 * (b + b.signum() * disc.sqrt());
            let (r1, r2) = (q / a, if q != 0.0 { cc / q } else { -b / a });
            roots = if r1 <= r2 { [r1, r2] } else { [r2, r1] };
        }
        for s in roots {
            if s.is_nan() || s <= MIN_DISTANCE_M {
                continue;
            }
            let p = origin + dir * s;
            let d = p - self.vertex;
            let t = d.dot(&self.axis);
            if c * (1.0 + k) * t > 1.0 + 1e-12 {
                continue; // the far sheet of the conic
            }
            let r2 = d.norm_squared() - t * t;
            if r2 > self.semi_diameter * self.semi_diameter {
                continue;
            }
            return Some((s, p));
        }
        None
    }

    /// Unit normal at a point of the surface; points to the front (−axis) near the vertex.
    #[inline]
    pub fn normal(&self, p: &Vec3) -> Vec3 {
        let d = p - self.vertex;
        let t = d.dot(&self.axis);
        let g = d * self.curvature + self.axis * (self.curvature * self.conic * t - 1.0);
        g * (1.0 / g.norm())
    }

    /// The implicit function F(p) (zero on the surface), m.
    pub fn implicit(&self, p: &Vec3) -> f64 {
        let d = p - self.vertex;
        let t = d.dot(&self.axis);
        self.curvature * (d.norm_squared() + self.conic * t * t) - 2.0 * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::prescription::conic_sag;

    fn surface(c: f64, k: f64) -> PlacedConic {
        PlacedConic {
            vertex: Vec3::new(0.0, 0.01, 0.0),
            axis: Vec3::new(0.0, -1.0, 0.0),
            curvature: c,
            conic: k,
            semi_diameter: 0.005,
        }
    }

    #[test]
    fn axial_ray_hits_the_vertex_with_normal_to_the_front() {
        for (c, k) in [
            (125.0, 0.0),
            (125.0, 1.5),
            (-180.0, 0.2),
            (0.0, 0.0),
            (100.0, -1.0),
        ] {
            let s = surface(c, k);
            let (dist, p) = s
                .intersect(&Vec3::new(0.0, 0.05, 0.0), &Vec3::new(0.0, -1.0, 0.0))
                .unwrap();
            assert!((dist - 0.04).abs() < 1e-15, "c {c} k {k}: {dist}");
            assert!((p - s.vertex).norm() < 1e-15);
            assert!((s.normal(&p) - Vec3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        }
    }

    #[test]
    fn hits_agree_with_the_sag_formula_for_oblique_rays() {
        for (c, k) in [
            (125.0, 0.0),
            (125.0, 1.5556),
            (-1.0 / 5.5e-3, 0.2087),
            (120.0, -0.5),
            (120.0, -2.0),
        ] {
            let s = surface(c, k);
            for (x0, dx, dz) in [(0.001, 0.1, 0.05), (-0.003, -0.2, 0.1), (0.004, 0.0, -0.3)] {
                let dir = Vec3::new(dx, -1.0, dz).normalize();
                let origin = Vec3::new(x0, 0.03, 0.0005);
                let Some((_, p)) = s.intersect(&origin, &dir) else {
                    continue;
                };
                assert!(s.implicit(&p).abs() < 1e-15, "{}", s.implicit(&p));
                let r = p.x.hypot(p.z);
                let t = s.vertex.y - p.y;
                let sag = conic_sag(c, k, r).unwrap();
                assert!((t - sag).abs() < 1e-14, "c {c} k {k}: {t} vs {sag}");
            }
        }
    }

    #[test]
    fn rays_from_inside_hit_the_vertex_sheet_only() {
        // Back lens surface seen from inside the lens (3 mm in front of its vertex).
        let s = surface(-1.0 / 5.5e-3, 0.2087);
        let origin = Vec3::new(0.001, 0.013, 0.0);
        let (_, q) = s.intersect(&origin, &Vec3::new(0.0, -1.0, 0.0)).unwrap();
        let sag = conic_sag(s.curvature, s.conic, 0.001).unwrap();
        assert!(((s.vertex.y - q.y) - sag).abs() < 1e-15);
        // Forwards only the far sheet of the ellipsoid lies ahead: no hit.
        assert!(s.intersect(&origin, &Vec3::new(0.0, 1.0, 0.0)).is_none());
    }

    #[test]
    fn beyond_the_semi_diameter_is_a_miss() {
        let s = surface(125.0, 0.0);
        assert!(
            s.intersect(&Vec3::new(0.0051, 0.05, 0.0), &Vec3::new(0.0, -1.0, 0.0))
                .is_none()
        );
    }
}
