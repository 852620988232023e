//! What happens at an interface: vector Snell refraction, mirror reflection and
//! the Fresnel reflectance of unpolarised light.
//!
//! With unit incident direction `d`, unit normal `N` turned against it
//! (`cos θi = −N·d ≥ 0`) and `η = n1/n2`:
//!
//! ```text
//! refraction: d' = η d + (η cos θi − cos θt) N,  cos θt = sqrt(1 − η² (1 − cos² θi))
//! reflection: d' = d − 2 (d·N) N
//! Fresnel:    rs = (n1 cos θi − n2 cos θt)/(n1 cos θi + n2 cos θt)
//!             rp = (n2 cos θi − n1 cos θt)/(n2 cos θi + n1 cos θt),  R = (rs² + rp²)/2
//! ```
//!
//! Snell's invariant `n1 (d × N) = n2 (d' × N)` holds to rounding.

use super::conic::Vec3;

/// The normal turned against `d` and `cos θi`.
#[inline]
fn facing(d: &Vec3, normal: &Vec3) -> (Vec3, f64) {
    let cos = -normal.dot(d);
    if cos >= 0.0 {
        (*normal, cos)
    } else {
        (-normal, -cos)
    }
}

/// Snell's law: refracted unit direction, `cos θi` and `cos θt`; `None` on
/// total internal reflection.
#[inline]
fn snell(d: &Vec3, normal: &Vec3, n1: f64, n2: f64) -> Option<(Vec3, f64, f64)> {
    let (n, cos_i) = facing(d, normal);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((d * eta + n * (eta * cos_i - cos_t), cos_i, cos_t))
}

/// Refracted unit direction from index `n1` into `n2`; `None` on total internal reflection.
#[inline]
pub fn refract(d: &Vec3, normal: &Vec3, n1: f64, n2: f64) -> Option<Vec3> {
    snell(d, normal, n1, n2).map(|(dir, _, _)| dir)
}

/// [`refract`] and the Fresnel reflectance of the same interface in one
/// pass (they share `cos θi` and `cos θt`): `(d', R)`; `None` on total
/// internal reflection.
#[inline]
pub fn refract_with_reflectance(d: &Vec3, normal: &Vec3, n1: f64, n2: f64) -> Option<(Vec3, f64)> {
    let (dir, cos_i, cos_t) = snell(d, normal, n1, n2)?;
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    Some((dir, 0.5 * (rs * rs + rp * rp)))
}

/// Mirror-reflected direction.
#[inline]
pub fn reflect(d: &Vec3, normal: &Vec3) -> Vec3 {
    d - normal * (2.0 * d.dot(normal))
}

/// Fresnel power reflectance of unpolarised light hitting the interface
/// `n1 → n2` along `d`; 1 under total internal reflection.
#[inline]
pub fn fresnel_reflectance(d: &Vec3, normal: &Vec3, n1: f64, n2: f64) -> f64 {
    let (_, cos_i) = facing(d, normal);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    0.5 * (rs * rs + rp * rp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snell_invariants_hold_to_1e_12() {
        let normals = [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.3, 0.9, -0.1).normalize(),
            Vec3::new(-0.5, 0.7, 0.4).normalize(),
        ];
        let dirs = [
            Vec3::new(0.1, -1.0, 0.05).normalize(),
            Vec3::new(-0.4, -0.8, 0.2).normalize(),
            Vec3::new(0.6, -0.5, -0.3).normalize(),
        ];
        for n in &normals {
            for d in &dirs {
                for (n1, n2) in [
                    (1.0, 1.3643),
                    (1.3643, 1.3252),
                    (1.3252, 1.4617),
                    (1.4617, 1.329),
                ] {
                    let Some(t) = refract(d, n, n1, n2) else {
                        // Only possible from the denser side beyond the critical angle.
                        assert!(n1 > n2 && (1.0 - d.dot(n).powi(2)).sqrt() > n2 / n1);
                        continue;
                    };
                    assert!((t.norm() - 1.0).abs() < 1e-12);
                    let lhs = d.cross(n) * n1;
                    let rhs = t.cross(n) * n2;
                    assert!((lhs - rhs).norm() < 1e-12, "{}", (lhs - rhs).norm());
                    // Incident, normal and refracted rays are coplanar.
                    assert!(d.cross(n).dot(&t).abs() < 1e-12);
                    // The ray keeps going through the interface.
                    assert!(t.dot(n).signum() == d.dot(n).signum());
                    let r = reflect(d, n);
                    assert!((r.norm() - 1.0).abs() < 1e-12);
                    assert!((r.dot(n) + d.dot(n)).abs() < 1e-12);
                    assert!((r.cross(n) - d.cross(n)).norm() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn fresnel_normal_incidence_and_brewster() {
        let n = Vec3::new(0.0, 1.0, 0.0);
        let d = Vec3::new(0.0, -1.0, 0.0);
        let r = fresnel_reflectance(&d, &n, 1.0, 1.3643);
        let expected = ((1.3643f64 - 1.0) / 2.3643).powi(2);
        assert!((r - expected).abs() < 1e-15);
        // At Brewster's angle rp = 0, so R = rs²/2.
        let (n1, n2) = (1.0f64, 1.5f64);
        let tb = (n2 / n1).atan();
        let d = Vec3::new(tb.sin(), -tb.cos(), 0.0);
        let ct = (1.0 - (tb.sin() / n2).powi(2)).sqrt();
        let rs = (n1 * tb.cos() - n2 * ct) / (n1 * tb.cos() + n2 * ct);
        assert!((fresnel_reflectance(&d, &n, n1, n2) - 0.5 * rs * rs).abs() < 1e-15);
    }

    #[test]
    fn fused_refraction_matches_the_separate_functions() {
        let normal = Vec3::new(0.3, 0.9, -0.1).normalize();
        for d in [
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.1, -1.0, 0.05).normalize(),
            Vec3::new(-0.6, -0.5, 0.3).normalize(),
            Vec3::new(0.2, 0.9, 0.1).normalize(),
        ] {
            for (n1, n2) in [(1.0, 1.3643), (1.4617, 1.329), (1.4617, 1.0)] {
                match (
                    refract(&d, &normal, n1, n2),
                    refract_with_reflectance(&d, &normal, n1, n2),
                ) {
                    (Some(t), Some((t2, r))) => {
                        assert_eq!(t, t2);
                        assert_eq!(r, fresnel_reflectance(&d, &normal, n1, n2));
                    }
                    (None, None) => {}
                    other => panic!("disagree for {d:?}, {n1} → {n2}: {other:?}"),
                }
            }
        }
    }

    #[test]
    fn total_internal_reflection_is_detected() {
        let n = Vec3::new(0.0, 1.0, 0.0);
        let d = Vec3::new(0.9, 0.3, 0.0).normalize();
        assert!(refract(&d, &n, 1.4617, 1.0).is_none());
        assert_eq!(fresnel_reflectance(&d, &n, 1.4617, 1.0), 1.0);
    }
}
