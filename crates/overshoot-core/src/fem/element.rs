//! P1/P2 Lagrange bases on the reference triangle and the isoparametric
//! P2 geometry map.
//!
//! For an element with P2 geometry nodes `x_k` (k = 0..6, see the module
//! doc of [`fem`](super)), `J(ξ) = Σ_k x_k ⊗ ∇̂φ_k(ξ)`, physical gradients are
//! `∇φ = J⁻ᵀ ∇̂φ`, and `dx = |det J| dξ`. With straight edges (midpoints at
//! the edge centres) the map is affine; curved boundaries move the midpoint
//! of their edges onto the curve (second-order geometry).

use super::quadrature::TriQuadrature;

/// P2 basis values at `(ξ, η)`.
pub fn p2_values(xi: f64, eta: f64) -> [f64; 6] {
    let l = [1.0 - xi - eta, xi, eta];
    [
        l[0] * (2.0 * l[0] - 1.0),
        l[1] * (2.0 * l[1] - 1.0),
        l[2] * (2.0 * l[2] - 1.0),
        4.0 * l[0] * l[1],
        4.0 * l[1] * l[2],
        4.0 * l[2] * l[0],
    ]
}

/// P2 basis gradients with respect to `(ξ, η)`.
pub fn p2_ref_gradients(xi: f64, eta: f64) -> [[f64; 2]; 6] {
    let l0 = 1.0 - xi - eta;
    // dL0 = (-1,-1), dL1 = (1,0), dL2 = (0,1)
    [
        [-(4.0 * l0 - 1.0), -(4.0 * l0 - 1.0)],
        [4.0 * xi - 1.0, 0.0],
        [0.0, 4.0 * eta - 1.0],
        [4.0 * (l0 - xi), -4.0 * xi],
        [4.0 * eta, 4.0 * xi],
        [-4.0 * eta, 4.0 * (l0 - eta)],
    ]
}

/// P1 basis values (barycentric coordinates) at `(ξ, η)`.
pub fn p1_values(xi: f64, eta: f64) -> [f64; 3] {
    [1.0 - xi - eta, xi, eta]
}

/// Everything an assembly loop needs at one quadrature point.
#[derive(Clone, Copy, Debug)]
pub struct QuadPoint {
    /// Physical position.
    pub x: [f64; 2],
    /// `|det J| · w_q`.
    pub jxw: f64,
    /// P2 basis values.
    pub phi2: [f64; 6],
    /// Physical P2 gradients `∇φ_i`.
    pub dphi2: [[f64; 2]; 6],
    /// P1 basis values.
    pub phi1: [f64; 3],
    /// Physical P1 gradients.
    pub dphi1: [[f64; 2]; 3],
}

/// Isoparametric P2 geometry of one triangle.
#[derive(Clone, Copy, Debug)]
pub struct ElementGeometry {
    /// Geometry nodes in P2 order.
    pub nodes: [[f64; 2]; 6],
}

impl ElementGeometry {
    /// Evaluates the element at every point of `quad`. Returns `None` if the
    /// map degenerates (`det J ≤ 0` at some point).
    pub fn quad_points(&self, quad: &TriQuadrature) -> Option<Vec<QuadPoint>> {
        let mut out = Vec::with_capacity(quad.weights.len());
        for (p, &w) in quad.points.iter().zip(&quad.weights) {
            out.push(self.eval(p[0], p[1], w)?);
        }
        Some(out)
    }

    /// Evaluates at one reference point with weight `w`.
    pub fn eval(&self, xi: f64, eta: f64, w: f64) -> Option<QuadPoint> {
        let phi2 = p2_values(xi, eta);
        let g = p2_ref_gradients(xi, eta);
        let mut x = [0.0; 2];
        let mut j = [[0.0; 2]; 2]; // j[r][c] = ∂x_r/∂ξ_c
        for k in 0..6 {
            for r in 0..2 {
                x[r] += phi2[k] * self.nodes[k][r];
                for c in 0..2 {
                    j[r][c] += self.nodes[k][r] * g[k][c];
                }
            }
        }
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if !(det > 0.0) {
            return None;
        }
        // J⁻ᵀ
        let inv_t = [
            [j[1][1] / det, -j[1][0] / det],
            [-j[0][1] / det, j[0][0] / det],
        ];
        let mut dphi2 = [[0.0; 2]; 6];
        for k in 0..6 {
            dphi2[k] = [
                inv_t[0][0] * g[k][0] + inv_t[0][1] * g[k][1],
                inv_t[1][0] * g[k][0] + inv_t[1][1] * g[k][1],
            ];
        }
        let g1 = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
        let mut dphi1 = [[0.0; 2]; 3];
        for k in 0..3 {
            dphi1[k] = [
                inv_t[0][0] * g1[k][0] + inv_t[0][1] * g1[k][1],
                inv_t[1][0] * g1[k][0] + inv_t[1][1] * g1[k][1],
            ];
        }
        Some(QuadPoint {
            x,
            jxw: det * w,
            phi2,
            dphi2,
            phi1: p1_values(xi, eta),
            dphi1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p2_basis_is_nodal_and_partitions_unity() {
        let nodes = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [0.5, 0.0],
            [0.5, 0.5],
            [0.0, 0.5],
        ];
        for (i, n) in nodes.iter().enumerate() {
            let v = p2_values(n[0], n[1]);
            for (j, vj) in v.iter().enumerate() {
                assert!((vj - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        let g = p2_ref_gradients(0.2, 0.3);
        for c in 0..2 {
            assert!(g.iter().map(|gi| gi[c]).sum::<f64>().abs() < 1e-14);
        }
    }

    #[test]
    fn gradients_match_finite_differences_on_a_curved_element() {
        let geo = ElementGeometry {
            nodes: [
                [0.0, 0.0],
                [2.0, 0.1],
                [0.3, 1.5],
                [1.0, -0.1],
                [1.2, 0.9],
                [0.1, 0.7],
            ],
        };
        let (xi, eta) = (0.25, 0.35);
        let q = geo.eval(xi, eta, 1.0).unwrap();
        // d/dξ of φ_k through x(ξ): ∇φ · ∂x/∂ξ must equal ∂φ/∂ξ.
        let h = 1e-6;
        let qp = geo.eval(xi + h, eta, 1.0).unwrap();
        let qm = geo.eval(xi - h, eta, 1.0).unwrap();
        let dx = [
            (qp.x[0] - qm.x[0]) / (2.0 * h),
            (qp.x[1] - qm.x[1]) / (2.0 * h),
        ];
        let g = p2_ref_gradients(xi, eta);
        for k in 0..6 {
            let chain = q.dphi2[k][0] * dx[0] + q.dphi2[k][1] * dx[1];
            assert!((chain - g[k][0]).abs() < 1e-8);
        }
    }
}
