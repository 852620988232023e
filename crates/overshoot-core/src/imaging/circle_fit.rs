//! Circle fits to 2-D points: algebraic (Kåsa, Taubin) and geometric
//! (Levenberg–Marquardt on the orthogonal distances).
//!
//! - Kåsa: minimise Σ (x² + y² + D x + E y + F)², linear least squares; biased
//!   towards small radii on short arcs, used as a fallback.
//! - Taubin: minimise Σ (A z + B x + C y + D)² with z = x² + y², subject to
//!   the gradient-weighted normalisation 4A²⟨z⟩ + B² + C² = 1 (centred data);
//!   solved by Newton's method on the characteristic cubic of the
//!   generalised eigenproblem. Nearly unbiased; the start of the geometric fit.
//! - Geometric: minimise Σ (‖pᵢ − c‖ − r)² over (cₓ, c_y, r) with
//!   Levenberg–Marquardt; the covariance σ̂²(JᵀJ)⁻¹ with σ̂² = Σ dᵢ²/(n − 3)
//!   gives the centre's standard error.
//!
//! Units: whatever the points are in (pixels here).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A fitted circle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    pub cx: f64,
    pub cy: f64,
    pub r: f64,
}

/// Result of the geometric fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeometricFit {
    pub circle: Circle,
    /// RMS orthogonal residual.
    pub rms: f64,
    /// Standard errors of cₓ, c_y, r (NaN with ≤ 3 points).
    pub sigma: [f64; 3],
    pub iterations: usize,
}

fn mean(p: &[(f64, f64)]) -> (f64, f64) {
    let n = p.len() as f64;
    let (sx, sy) = p.iter().fold((0.0, 0.0), |a, q| (a.0 + q.0, a.1 + q.1));
    (sx / n, sy / n)
}

/// Kåsa fit; `None` for fewer than 3 points or collinear points.
pub fn fit_kasa(p: &[(f64, f64)]) -> Option<Circle> {
    if p.len() < 3 {
        return None;
    }
    let (mx, my) = mean(p);
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for &(x, y) in p {
        let (u, v) = (x - mx, y - my);
        let row = Vector3::new(u, v, 1.0);
        a += row * row.transpose();
        b += row * -(u * u + v * v);
    }
    let s = a.lu().solve(&b)?;
    let (cu, cv) = (-s[0] / 2.0, -s[1] / 2.0);
    let r2 = cu * cu + cv * cv - s[2];
    (r2 > 0.0 && r2.is_finite()).then(|| Circle {
        cx: cu + mx,
        cy: cv + my,
        r: r2.sqrt(),
    })
}

/// Taubin fit; `None` for fewer than 3 points or degenerate input.
pub fn fit_taubin(p: &[(f64, f64)]) -> Option<Circle> {
    if p.len() < 3 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = mean(p);
    let (mut mxx, mut myy, mut mxy, mut mxz, mut myz, mut mzz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y) in p {
        let (u, v) = (x - mx, y - my);
        let z = u * u + v * v;
        mxx += u * u;
        myy += v * v;
        mxy += u * v;
        mxz += u * z;
        myz += v * z;
        mzz += z * z;
    }
    let (mxx, myy, mxy, mxz, myz, mzz) = (mxx / n, myy / n, mxy / n, mxz / n, myz / n, mzz / n);
    let mz = mxx + myy;
    let cov_xy = mxx * myy - mxy * mxy;
    let var_z = mzz - mz * mz;
    // Characteristic cubic a3 η³ + a2 η² + a1 η + a0.
    let a3 = 4.0 * mz;
    let a2 = -3.0 * mz * mz - mzz;
    let a1 = var_z * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz;
    let a0 = mxz * (mxz * myy - myz * mxy) + myz * (myz * mxx - mxz * mxy) - var_z * cov_xy;
    let (mut eta, mut val) = (0.0f64, a0);
    for _ in 0..99 {
        let d = a1 + eta * (2.0 * a2 + 3.0 * a3 * eta);
        let next = eta - val / d;
        if !next.is_finite() || next == eta {
            break;
        }
        let nval = a0 + next * (a1 + next * (a2 + next * a3));
        if nval.abs() >= val.abs() {
            break;
        }
        eta = next;
        val = nval;
    }
    let det = eta * eta - eta * mz + cov_xy;
    if det.abs() < 1e-300 {
        return None;
    }
    let cu = (mxz * (myy - eta) - myz * mxy) / det / 2.0;
    let cv = (myz * (mxx - eta) - mxz * mxy) / det / 2.0;
    let r = (cu * cu + cv * cv + mz).sqrt();
    (r.is_finite() && cu.is_finite() && cv.is_finite()).then_some(Circle {
        cx: cu + mx,
        cy: cv + my,
        r,
    })
}

/// Orthogonal residuals ‖pᵢ − c‖ − r.
pub fn residuals(c: &Circle, p: &[(f64, f64)]) -> Vec<f64> {
    p.iter()
        .map(|&(x, y)| ((x - c.cx).powi(2) + (y - c.cy).powi(2)).sqrt() - c.r)
        .collect()
}

/// Geometric fit from a starting circle (Levenberg–Marquardt).
pub fn fit_geometric(p: &[(f64, f64)], start: Circle) -> Option<GeometricFit> {
    if p.len() < 3 {
        return None;
    }
    let cost = |c: &Circle| residuals(c, p).iter().map(|d| d * d).sum::<f64>();
    let mut c = start;
    let mut f = cost(&c);
    let mut lambda = 1e-3;
    let mut it = 0;
    let mut converged = false;
    let normal = |c: &Circle| {
        let mut jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        for &(x, y) in p {
            let (dx, dy) = (x - c.cx, y - c.cy);
            let rho = (dx * dx + dy * dy).sqrt().max(1e-12);
            let j = Vector3::new(-dx / rho, -dy / rho, -1.0);
            let res = rho - c.r;
            jtj += j * j.transpose();
            jtr += j * res;
        }
        (jtj, jtr)
    };
    while it < 100 && !converged {
        it += 1;
        let (jtj, jtr) = normal(&c);
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj;
            for k in 0..3 {
                a[(k, k)] *= 1.0 + lambda;
                a[(k, k)] += 1e-15;
            }
            let Some(step) = a.lu().solve(&(-jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = Circle {
                cx: c.cx + step[0],
                cy: c.cy + step[1],
                r: c.r + step[2],
            };
            let ft = cost(&trial);
            if ft.is_finite() && ft <= f {
                let small = step.norm() < 1e-10 * (1.0 + c.r.abs());
                c = trial;
                let rel = (f - ft) / f.max(1e-300);
                f = ft;
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                converged = small || rel < 1e-14;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let n = p.len();
    let rms = (f / n as f64).sqrt();
    let sigma = if n > 3 {
        let s2 = f / (n - 3) as f64;
        let (jtj, _) = normal(&c);
        match jtj.try_inverse() {
            Some(inv) => [
                (s2 * inv[(0, 0)]).max(0.0).sqrt(),
                (s2 * inv[(1, 1)]).max(0.0).sqrt(),
                (s2 * inv[(2, 2)]).max(0.0).sqrt(),
            ],
            None => [f64::NAN; 3],
        }
    } else {
        [f64::NAN; 3]
    };
    Some(GeometricFit {
        circle: c,
        rms,
        sigma,
        iterations: it,
    })
}

/// Taubin (Kåsa if Taubin fails), then geometric refinement.
pub fn fit_circle(p: &[(f64, f64)]) -> Option<GeometricFit> {
    let start = fit_taubin(p).or_else(|| fit_kasa(p))?;
    fit_geometric(p, start)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(cx: f64, cy: f64, r: f64, a0: f64, a1: f64, n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                let a = a0 + (a1 - a0) * k as f64 / (n - 1) as f64;
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .collect()
    }

    #[test]
    fn exact_points_give_exact_circle_for_every_method() {
        let p = arc(612.3, 401.7, 75.2, -1.5, 1.6, 7);
        for c in [
            fit_kasa(&p).unwrap(),
            fit_taubin(&p).unwrap(),
            fit_circle(&p).unwrap().circle,
        ] {
            assert!((c.cx - 612.3).abs() < 1e-8, "{c:?}");
            assert!((c.cy - 401.7).abs() < 1e-8, "{c:?}");
            assert!((c.r - 75.2).abs() < 1e-8, "{c:?}");
        }
    }

    #[test]
    fn geometric_fit_beats_kasa_on_a_noisy_short_arc() {
        // Deterministic perturbations alternating in sign along the radius.
        let clean = arc(0.0, 0.0, 50.0, 0.0, 1.2, 9);
        let p: Vec<_> = clean
            .iter()
            .enumerate()
            .map(|(k, &(x, y))| {
                let s = if k % 2 == 0 { 0.3 } else { -0.3 };
                (x * (1.0 + s / 50.0), y * (1.0 + s / 50.0))
            })
            .collect();
        let k = fit_kasa(&p).unwrap();
        let g = fit_circle(&p).unwrap();
        let rk = residuals(&k, &p).iter().map(|d| d * d).sum::<f64>();
        let rg = residuals(&g.circle, &p).iter().map(|d| d * d).sum::<f64>();
        assert!(rg <= rk + 1e-12, "geometric {rg} vs kasa {rk}");
        assert!(g.sigma[0].is_finite() && g.sigma[0] > 0.0);
    }

    #[test]
    fn collinear_points_are_refused_or_huge() {
        let p = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)];
        if let Some(c) = fit_kasa(&p) {
            assert!(c.r > 1e6);
        }
        assert!(fit_kasa(&p[..2]).is_none());
    }
}
