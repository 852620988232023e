//! Circle through spot centres: an algebraic (Kåsa) fit refined by a
//! geometric (orthogonal distance) Gauss–Newton fit.
//!
//! Algebraic: minimise `Σ (x² + y² + D x + E y + F)²` (linear least squares on
//! centred coordinates), centre `(−D/2, −E/2)`, radius `sqrt(D²/4 + E²/4 − F)`.
//! Geometric: minimise `Σ (|pᵢ − c| − r)²` over `(cx, cy, r)` by Gauss–Newton
//! with step halving, started from the algebraic circle.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Circle {
    /// Centre (x, z), m.
    pub center_m: [f64; 2],
    pub radius_m: f64,
    /// Root-mean-square geometric residual, m.
    pub rms_residual_m: f64,
}

/// |p − c|; plain `sqrt` (not `hypot`): spot coordinates are far from
/// overflow, and this is the fit's inner loop.
#[inline]
fn distance(p: &[f64; 2], c: [f64; 2]) -> f64 {
    let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
    (dx * dx + dy * dy).sqrt()
}

fn geometric_cost(points: &[[f64; 2]], c: [f64; 2], r: f64) -> f64 {
    points.iter().map(|p| (distance(p, c) - r).powi(2)).sum()
}

/// Algebraic circle, `None` for fewer than 3 points or collinear ones.
pub fn fit_algebraic(points: &[[f64; 2]]) -> Option<Circle> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let scale = points
        .iter()
        .map(|p| (p[0] - mx).hypot(p[1] - my))
        .fold(0.0, f64::max);
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    // Collinear points: the scatter matrix of the centred points is (nearly) rank 1.
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let (x, y) = ((p[0] - mx) / scale, (p[1] - my) / scale);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    let half_trace = 0.5 * (sxx + syy);
    let spread = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    if half_trace - spread < 1e-12 * (half_trace + spread) {
        return None;
    }
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    for p in points {
        let (x, y) = ((p[0] - mx) / scale, (p[1] - my) / scale);
        let row = Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb -= row * (x * x + y * y);
    }
    let sol = ata.lu().solve(&atb)?;
    let (cx, cy) = (-0.5 * sol[0], -0.5 * sol[1]);
    let r2 = cx * cx + cy * cy - sol[2];
    if r2.is_nan() || r2 <= 0.0 || !sol.iter().all(|v| v.is_finite()) || r2.sqrt() > 1e6 {
        return None;
    }
    let center = [mx + cx * scale, my + cy * scale];
    let radius = r2.sqrt() * scale;
    Some(Circle {
        center_m: center,
        radius_m: radius,
        rms_residual_m: (geometric_cost(points, center, radius) / n).sqrt(),
    })
}

/// Geometric circle started from the algebraic one.
pub fn fit_circle(points: &[[f64; 2]]) -> Option<Circle> {
    let start = fit_algebraic(points)?;
    let (mut c, mut r) = (start.center_m, start.radius_m);
    let mut cost = geometric_cost(points, c, r);
    for _ in 0..50 {
        let mut jtj = Matrix3::<f64>::zeros();
        let mut jte = Vector3::<f64>::zeros();
        for p in points {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let d = (dx * dx + dy * dy).sqrt();
            if d == 0.0 {
                return Some(start);
            }
            let row = Vector3::new(-dx / d, -dy / d, -1.0);
            jtj += row * row.transpose();
            jte += row * (d - r);
        }
        let Some(step) = jtj.lu().solve(&(-jte)) else {
            break;
        };
        let mut lambda = 1.0;
        let mut improved = false;
        while lambda > 1e-8 {
            let cn = [c[0] + lambda * step[0], c[1] + lambda * step[1]];
            let rn = r + lambda * step[2];
            let cost_n = geometric_cost(points, cn, rn);
            if cost_n <= cost {
                improved = cost - cost_n > 1e-30 + 1e-16 * cost;
                (c, r, cost) = (cn, rn, cost_n);
                break;
            }
            lambda *= 0.5;
        }
        // Converged: no decrease, or a step below 1e-12 of the radius (≈ 1 fm
        // for a 1 mm ring; the next step would be far smaller still).
        let step_norm = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
        if !improved || lambda * step_norm <= 1e-12 * r.abs() {
            break;
        }
    }
    Some(Circle {
        center_m: c,
        radius_m: r.abs(),
        rms_residual_m: (cost / points.len() as f64).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_points_give_the_exact_circle() {
        let (cx, cy, r) = (0.3e-3, -0.2e-3, 1.1e-3);
        let pts: Vec<[f64; 2]> = (0..7)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / 6.0;
                [cx + r * a.cos(), cy + r * a.sin()]
            })
            .collect();
        let c = fit_circle(&pts).unwrap();
        assert!((c.center_m[0] - cx).abs() < 1e-15 && (c.center_m[1] - cy).abs() < 1e-15);
        assert!((c.radius_m - r).abs() < 1e-15);
    }

    #[test]
    fn geometric_fit_beats_algebraic_on_noisy_arc() {
        // Deterministic perturbations on a semicircle: the geometric cost can only drop.
        let pts: Vec<[f64; 2]> = (0..7)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / 6.0;
                let e = 1e-5 * ((i * 7919 % 13) as f64 / 13.0 - 0.5);
                [(1e-3 + e) * a.cos(), (1e-3 + e) * a.sin()]
            })
            .collect();
        let alg = fit_algebraic(&pts).unwrap();
        let geo = fit_circle(&pts).unwrap();
        assert!(geo.rms_residual_m <= alg.rms_residual_m);
        assert!(geo.center_m[0].abs() < 2e-5 && geo.center_m[1].abs() < 2e-5);
    }

    #[test]
    fn too_few_or_collinear_points_are_refused() {
        assert!(fit_circle(&[[0.0, 0.0], [1.0, 1.0]]).is_none());
        assert!(fit_circle(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]).is_none());
    }
}
