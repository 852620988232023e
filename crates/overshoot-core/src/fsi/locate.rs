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
        let wsum: f64 = self.weights.iter().sum();
        if wsum <= 0.0 {
            return (0.0, [0.0, 0.0]);
        }
        let mut xr = [0.0; 2];
        let mut xd = [0.0; 2];
        for ((&i, &w), x) in self.nodes.iter().zip(&self.weights).zip(&self.reference) {
            for c in 0..2 {
                xr[c] += w * x[c] / wsum;
                xd[c] += w * (x[c] + u[c * n_v + i]) / wsum;
            }
        }
        let (mut s, mut cdot) = (0.0, 0.0);
        for ((&i, &w), x) in self.nodes.iter().zip(&self.weights).zip(&self.reference) {
            let a = [x[0] - xr[0], x[1] - xr[1]];
            let b = [x[0] + u[i] - xd[0], x[1] + u[n_v + i] - xd[1]];
            s += w * (a[0] * b[1] - a[1] * b[0]);
            cdot += w * (a[0] * b[0] + a[1] * b[1]);
        }
        let phi = s.atan2(cdot);
        let (sn, cs) = phi.sin_cos();
        let r = [pivot[0] - xr[0], pivot[1] - xr[1]];
        let moved = [cs * r[0] - sn * r[1] + xd[0], sn * r[0] + cs * r[1] + xd[1]];
        (phi, [moved[0] - pivot[0], moved[1] - pivot[1]])
    }
}
