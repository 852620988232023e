//! Element quality as COMSOL reports it: one minus the equiangular skew,
//!
//! ```text
//! q = 1 − max( (θ_max − 60°)/120°, (60° − θ_min)/60° )
//! ```
//!
//! 1 for an equilateral triangle, 0 for a degenerate one (an angle of 0° or 180°).

use super::TriMesh;
use nalgebra::Point2;

/// Quality of the triangle `a, b, c` (any orientation).
pub fn triangle_quality(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> f64 {
    let angle = |p: Point2<f64>, q: Point2<f64>, r: Point2<f64>| {
        let (u, v) = (q - p, r - p);
        let cross = u.perp(&v).abs();
        cross.atan2(u.dot(&v)).to_degrees()
    };
    let (t0, t1) = (angle(a, b, c), angle(b, c, a));
    let t2 = 180.0 - t0 - t1;
    let max = t0.max(t1).max(t2);
    let min = t0.min(t1).min(t2);
    (1.0 - ((max - 60.0) / 120.0).max((60.0 - min) / 60.0)).clamp(0.0, 1.0)
}

/// Quality of every triangle of `mesh`, in triangle order.
pub fn element_quality(mesh: &TriMesh) -> Vec<f64> {
    mesh.triangles
        .iter()
        .map(|&[a, b, c]| triangle_quality(mesh.nodes[a], mesh.nodes[b], mesh.nodes[c]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilateral_right_and_flat_triangles() {
        let o = Point2::new(0.0, 0.0);
        let q = triangle_quality(
            o,
            Point2::new(1.0, 0.0),
            Point2::new(0.5, 3f64.sqrt() / 2.0),
        );
        assert!((q - 1.0).abs() < 1e-12);
        // Right isosceles: angles 90, 45, 45 → max((90−60)/120, (60−45)/60) = 0.25.
        let q = triangle_quality(o, Point2::new(1.0, 0.0), Point2::new(0.0, 1.0));
        assert!((q - 0.75).abs() < 1e-12);
        let q = triangle_quality(o, Point2::new(1.0, 0.0), Point2::new(2.0, 0.0));
        assert_eq!(q, 0.0);
    }
}
