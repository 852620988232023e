//! Point location, P2 interpolation at points, and the rigid-body fit of a
//! region (lens pose).
//!
//! Lens pose: with reference positions `X_i` of the region's vertices,
//! displaced positions `x_i = X_i + u_i` and lumped area weights `w_i`
//! (one third of each adjacent triangle's area), the best rigid motion
//! `x ≈ R(φ)(X − X̄) + x̄` in the weighted least-squares sense has the
//! weighted centroids `X̄, x̄` and
//! `φ = atan2(Σ w (X_i − X̄) × (x_i − x̄), Σ w (X_i − X̄)·(x_i − x̄))`.
//! The pivot D moves to `D' = R(φ)(D − X̄) + x̄`; decentration is
//! `(D' − D)·e_⊥` with `e_⊥` the optical axis `e_a` turned by +90°, and tilt is φ.

use crate::fem::element::p2_values;
use crate::fem::space::P2Space;
use crate::mesh::TriMesh;

/// Triangle containing `p` and the reference coordinates `(ξ, η)` there
/// (from the straight-sided vertices).
pub fn locate(mesh: &TriMesh, p: [f64; 2]) -> Option<(usize, [f64; 2])> {
    let mut best: Option<(usize, [f64; 2], f64)> = None;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let (a, b, c) = (mesh.nodes[tri[0]], mesh.nodes[tri[1]], mesh.nodes[tri[2]]);
        let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if det == 0.0 {
            continue;
        }
        let xi = ((p[0] - a.x) * (c.y - a.y) - (c.x - a.x) * (p[1] - a.y)) / det;
        let eta = ((b.x - a.x) * (p[1] - a.y) - (p[0] - a.x) * (b.y - a.y)) / det;
        let m = xi.min(eta).min(1.0 - xi - eta);
        if best.is_none_or(|(_, _, bm)| m > bm) {
            best = Some((t, [xi, eta], m));
        }
    }
    best.filter(|b| b.2 > -1e-9).map(|(t, r, _)| (t, r))
}

/// Interpolates the P2 vector field `f` (layout `[x (n_v), y (n_v)]`) at a located point.
pub fn interpolate(space: &P2Space, f: &[f64], t: usize, r: [f64; 2]) -> [f64; 2] {
    let n_v = space.n_dofs();
    let phi = p2_values(r[0], r[1]);
    let d = space.elem_dofs[t];
    let mut out = [0.0; 2];
    for a in 0..6 {
        out[0] += phi[a] * f[d[a]];
        out[1] += phi[a] * f[n_v + d[a]];
    }
    out
}

/// Weighted vertices of a region, ready for rigid fits.
#[derive(Clone, Debug)]
pub struct RigidFit {
    pub nodes: Vec<usize>,
    pub weights: Vec<f64>,
    pub reference: Vec<[f64; 2]>,
}

impl RigidFit {
    /// Vertices of region `region` with lumped area weights.
    pub fn for_region(mesh: &TriMesh, region: usize) -> Self {
        let mut w = vec![0.0; mesh.nodes.len()];
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if mesh.triangle_region[t] == region {
                let a = mesh.triangle_area_m2(t).abs() / 3.0;
                for &v in tri {
                    w[v] += a;
                }
            }
        }
        let nodes: Vec<usize> = (0..w.len()).filter(|&i| w[i] > 0.0).collect();
        Self {
            weights: nodes.iter().map(|&i| w[i]).collect(),
            reference: nodes
                .iter()
                .map(|&i| [mesh.nodes[i].x, mesh.nodes[i].y])
                .collect(),
            nodes,
        }
    }

    /// Best rigid motion for vertex displacements `u` (layout `[x (n_v), y (n_v)]`):
    /// returns `(φ rad, displacement of pivot)`.
    pub fn fit(&self, u: &[f64], n_v: usize, pivot: [f64; 2]) -> (f64, [f64; 2]) {
        self.rest().motion(&self.moments(u, n_v), pivot)
    }

    /// What the fit needs of the reference configuration.
    pub fn rest(&self) -> FitRest {
        let wsum: f64 = self.weights.iter().sum();
        let mut centroid = [0.0; 2];
        if wsum > 0.0 {
            for (&w, x) in self.weights.iter().zip(&self.reference) {
                for c in 0..2 {
                    centroid[c] += w * x[c] / wsum;
                }
            }
        }
        let spread = self
            .weights
            .iter()
            .zip(&self.reference)
            .map(|(&w, x)| w * ((x[0] - centroid[0]).powi(2) + (x[1] - centroid[1]).powi(2)))
            .sum();
        FitRest {
            weight: wsum,
            centroid,
            spread,
        }
    }

    /// The four weighted sums of the displacement the fit reads — linear
    /// in `u`, so a reduced model can apply them to its basis once (see
    /// [`FitMoments`]).
    pub fn moments(&self, u: &[f64], n_v: usize) -> FitMoments {
        let rest = self.rest();
        let mut m = FitMoments::default();
        for ((&i, &w), x) in self.nodes.iter().zip(&self.weights).zip(&self.reference) {
            let a = [x[0] - rest.centroid[0], x[1] - rest.centroid[1]];
            let d = [u[i], u[n_v + i]];
            m.sum_w_u[0] += w * d[0];
            m.sum_w_u[1] += w * d[1];
            m.cross += w * (a[0] * d[1] - a[1] * d[0]);
            m.dot += w * (a[0] * d[0] + a[1] * d[1]);
        }
        m
    }
}

/// The reference configuration of a [`RigidFit`]: total weight `Σ w`,
/// centroid `X̄` (m) and spread `Σ w |X − X̄|²` (m²·weight).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitRest {
    pub weight: f64,
    pub centroid: [f64; 2],
    pub spread: f64,
}

impl FitRest {
    /// The rigid fit `(φ rad, displacement of the pivot)` from the
    /// moments of a displacement: with `a_i = X_i − X̄`, `Σ w a_i = 0`, so
    /// `Σ w a_i × (x_i − x̄) = Σ w a_i × u_i` and
    /// `Σ w a_i·(x_i − x̄) = Σ w |a_i|² + Σ w a_i·u_i` exactly.
    pub fn motion(&self, m: &FitMoments, pivot: [f64; 2]) -> (f64, [f64; 2]) {
        if self.weight <= 0.0 {
            return (0.0, [0.0, 0.0]);
        }
        let xr = self.centroid;
        let xd = [
            xr[0] + m.sum_w_u[0] / self.weight,
            xr[1] + m.sum_w_u[1] / self.weight,
        ];
        let phi = m.cross.atan2(self.spread + m.dot);
        let (sn, cs) = phi.sin_cos();
        let r = [pivot[0] - xr[0], pivot[1] - xr[1]];
        let moved = [cs * r[0] - sn * r[1] + xd[0], sn * r[0] + cs * r[1] + xd[1]];
        (phi, [moved[0] - pivot[0], moved[1] - pivot[1]])
    }
}

/// The weighted sums of a displacement field a [`RigidFit`] reads:
/// `Σ w u` and, with `a = X − X̄`, `Σ w a × u` and `Σ w a·u`. Linear in
/// `u`: the moments of a sum are the sums of the moments.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitMoments {
    pub sum_w_u: [f64; 2],
    pub cross: f64,
    pub dot: f64,
}

impl FitMoments {
    /// The moments as `[Σ w u_x, Σ w u_y, cross, dot]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.sum_w_u[0], self.sum_w_u[1], self.cross, self.dot]
    }

    /// From `[Σ w u_x, Σ w u_y, cross, dot]`.
    pub fn from_array(a: [f64; 4]) -> Self {
        Self {
            sum_w_u: [a[0], a[1]],
            cross: a[2],
            dot: a[3],
        }
    }
}

#[cfg(test)]
mod fit_tests {
    use super::*;

    fn square_fit() -> RigidFit {
        RigidFit {
            nodes: vec![0, 1, 2, 3, 4],
            weights: vec![1.0, 2.0, 1.0, 0.5, 1.5],
            reference: vec![[0.0, 0.0], [1.0, 0.1], [1.2, 1.0], [0.1, 0.9], [0.6, 0.4]],
        }
    }

    #[test]
    fn a_rigid_motion_is_recovered_exactly() {
        let fit = square_fit();
        let (phi, t) = (0.3_f64, [0.05, -0.02]);
        let (sn, cs) = phi.sin_cos();
        let n = fit.nodes.len();
        let mut u = vec![0.0; 2 * n];
        for (k, x) in fit.reference.iter().enumerate() {
            u[k] = cs * x[0] - sn * x[1] + t[0] - x[0];
            u[n + k] = sn * x[0] + cs * x[1] + t[1] - x[1];
        }
        let pivot = [0.5, 0.5];
        let (got, d) = fit.fit(&u, n, pivot);
        assert!((got - phi).abs() < 1e-14, "{got}");
        let want = [
            cs * pivot[0] - sn * pivot[1] + t[0] - pivot[0],
            sn * pivot[0] + cs * pivot[1] + t[1] - pivot[1],
        ];
        assert!((d[0] - want[0]).abs() < 1e-14 && (d[1] - want[1]).abs() < 1e-14);
    }

    #[test]
    fn moments_are_linear_in_the_displacement() {
        let fit = square_fit();
        let n = fit.nodes.len();
        let u1: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.37).sin() * 1e-3).collect();
        let u2: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.91).cos() * 1e-3).collect();
        let sum: Vec<f64> = u1.iter().zip(&u2).map(|(a, b)| 2.0 * a - 3.0 * b).collect();
        let (m1, m2, ms) = (
            fit.moments(&u1, n).to_array(),
            fit.moments(&u2, n).to_array(),
            fit.moments(&sum, n).to_array(),
        );
        for k in 0..4 {
            assert!((ms[k] - (2.0 * m1[k] - 3.0 * m2[k])).abs() < 1e-15, "{k}");
        }
    }
}
