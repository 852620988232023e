//! The consistent tangent of the St. Venant–Kirchhoff remainders of
//! [`super::svk`] on one P2/P1 element, for Newton iterations.
//!
//! With `H = ∇u`, `F = I + H`, `S = 2G E − p I` (mixed pressure
//! `p = −λ tr E`) the remainders are `N(H, p) = P − σ_lin` and
//! `tr E − tr ε = ½|H|²`. Their derivatives:
//!
//! ```text
//! ∂N/∂H [dH] = dH S + 2G F sym(Fᵀ dH) − 2G sym(dH)
//! ∂N/∂p      = −H                      (P = F S ∋ −p F, σ_lin ∋ −p I)
//! ∂(½|H|²)/∂H [dH] = H : dH
//! ```
//!
//! The first is the geometric stiffness of the current stress
//! (`dH S : ∇w = S : dHᵀ∇w`) plus the material stiffness of the rotated
//! strain, minus the linear stiffness already in the matrix; it is
//! symmetric in `(du, w)`. The pressure coupling and the constraint
//! derivative are the same matrix `C_mj = ∫ ψ_m H : ∇φ_j`, so the
//! linearised mixed system stays symmetric:
//!
//! ```text
//! δ(∫ N : ∇w)      = K_N δu − Cᵀ δp
//! δ(∫ ψ ½|H|²)     = C δu
//! ```
//!
//! Units: `K_N` in N/m per m of displacement (Pa), `C` in m per m.

use super::element::QuadPoint;
use super::local::eval_vector;

/// The tangent of both remainders on one element at a state `(u, p)`.
#[derive(Clone, Debug, PartialEq)]
pub struct SvkElementTangent {
    /// `K_N[i][j] = ∂(∫ N : ∇φ_i)/∂u_j` over the 12 local velocity dofs
    /// (`[x of nodes 0..6, y of nodes 0..6]`), Pa.
    pub stiffness: [[f64; 12]; 12],
    /// `C[m][j] = ∂(∫ ψ_m ½|H|²)/∂u_j = ∫ ψ_m H : ∇φ_j` (dimensionless);
    /// the momentum remainder's pressure derivative is `−Cᵀ`.
    pub coupling: [[f64; 12]; 3],
}

/// `K_N` and `C` of the module doc on one element: `u` the local P2
/// displacement, `p` the local P1 solid pressure (`−λ tr E`), `shear` G.
pub fn svk_tangent_p2(
    qps: &[QuadPoint],
    shear: f64,
    u: &[f64; 12],
    p: &[f64; 3],
) -> SvkElementTangent {
    let mut stiffness = [[0.0; 12]; 12];
    let mut coupling = [[0.0; 12]; 3];
    for q in qps {
        let (_, h) = eval_vector(q, u);
        let pq = p[0] * q.phi1[0] + p[1] * q.phi1[1] + p[2] * q.phi1[2];
        let f = [[1.0 + h[0][0], h[0][1]], [h[1][0], 1.0 + h[1][1]]];
        let s = second_piola(h, pq, shear);
        for l in 0..2 {
            for b in 0..6 {
                let j = l * 6 + b;
                let g = q.dphi2[b];
                // dH = e_l ⊗ g
                let dn = remainder_derivative(&f, &s, shear, l, g);
                for k in 0..2 {
                    for a in 0..6 {
                        let ga = q.dphi2[a];
                        stiffness[k * 6 + a][j] += q.jxw * (dn[k][0] * ga[0] + dn[k][1] * ga[1]);
                    }
                }
                let h_dh = h[l][0] * g[0] + h[l][1] * g[1];
                for m in 0..3 {
                    coupling[m][j] += q.jxw * q.phi1[m] * h_dh;
                }
            }
        }
    }
    SvkElementTangent {
        stiffness,
        coupling,
    }
}

/// `S = 2G E − p I` with `E = ε + ½HᵀH`.
fn second_piola(h: [[f64; 2]; 2], p: f64, shear: f64) -> [[f64; 2]; 2] {
    let mut s = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let hth = h[0][i] * h[0][j] + h[1][i] * h[1][j];
            let e = 0.5 * (h[i][j] + h[j][i]) + 0.5 * hth;
            s[i][j] = 2.0 * shear * e - if i == j { p } else { 0.0 };
        }
    }
    s
}

/// `∂N/∂H [dH]` for `dH = e_l ⊗ g` (row `l` is `g`, the other row 0).
fn remainder_derivative(
    f: &[[f64; 2]; 2],
    s: &[[f64; 2]; 2],
    shear: f64,
    l: usize,
    g: [f64; 2],
) -> [[f64; 2]; 2] {
    // Fᵀ dH: (Fᵀ dH)[i][j] = Σ_k F[k][i] dH[k][j] = F[l][i] g[j]
    let mut sym_ft_dh = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            sym_ft_dh[i][j] = 0.5 * (f[l][i] * g[j] + f[l][j] * g[i]);
        }
    }
    let mut dn = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            // dH S: row l only
            let dh_s = if i == l {
                g[0] * s[0][j] + g[1] * s[1][j]
            } else {
                0.0
            };
            let f_sym = f[i][0] * sym_ft_dh[0][j] + f[i][1] * sym_ft_dh[1][j];
            let dh_ij = if i == l { g[j] } else { 0.0 };
            let dh_ji = if j == l { g[i] } else { 0.0 };
            let sym_dh = 0.5 * (dh_ij + dh_ji);
            dn[i][j] = dh_s + 2.0 * shear * (f_sym - sym_dh);
        }
    }
    dn
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::element::ElementGeometry;
    use crate::fem::quadrature::TriQuadrature;
    use crate::fem::svk::svk_remainder_p2;

    fn element() -> Vec<QuadPoint> {
        let v = [[0.0, 0.0], [1.2e-3, 0.2e-3], [0.3e-3, 0.9e-3]];
        let mid = |a: usize, b: usize| [0.5 * (v[a][0] + v[b][0]), 0.5 * (v[a][1] + v[b][1])];
        let geometry = ElementGeometry {
            nodes: [v[0], v[1], v[2], mid(0, 1), mid(1, 2), mid(2, 0)],
        };
        geometry.quad_points(&TriQuadrature::degree5()).unwrap()
    }

    /// A large, general state: 30 % strains and a rotation, a nonzero
    /// pressure varying over the element.
    fn state() -> ([f64; 12], [f64; 3]) {
        let mut u = [0.0; 12];
        for (i, x) in u.iter_mut().enumerate() {
            *x = 1e-4 * (((i * 7 + 3) % 11) as f64 - 5.0) * if i % 3 == 0 { 2.0 } else { 1.0 };
        }
        (u, [2.0e4, -1.5e4, 0.7e4])
    }

    /// Central differences of the remainders (`svk_remainder_p2`) equal the
    /// tangent's columns: `K_N` and `C` in the displacement, `−Cᵀ` in the
    /// pressure. Step 1e-7 of the displacement scale; O(h²) error.
    #[test]
    fn tangent_equals_finite_differences_of_the_remainders() {
        let qps = element();
        let shear = 3.0e5;
        let (u, p) = state();
        let tan = svk_tangent_p2(&qps, shear, &u, &p);
        let (r0, _) = svk_remainder_p2(&qps, shear, &u, &p);
        let scale_r = r0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(scale_r > 0.0);
        let h = 1e-11;
        let mut worst_k = 0.0f64;
        let mut worst_c = 0.0f64;
        let mut max_k = 0.0f64;
        for j in 0..12 {
            let (mut up, mut um) = (u, u);
            up[j] += h;
            um[j] -= h;
            let (rp, cp) = svk_remainder_p2(&qps, shear, &up, &p);
            let (rm, cm) = svk_remainder_p2(&qps, shear, &um, &p);
            for i in 0..12 {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                worst_k = worst_k.max((fd - tan.stiffness[i][j]).abs());
                max_k = max_k.max(tan.stiffness[i][j].abs());
            }
            for m in 0..3 {
                let fd = (cp[m] - cm[m]) / (2.0 * h);
                worst_c = worst_c.max((fd - tan.coupling[m][j]).abs());
            }
        }
        assert!(worst_k < 1e-6 * max_k, "K_N: {worst_k:e} of {max_k:e}");
        let max_c = tan
            .coupling
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(
            max_c > 1e-3 && worst_c < 1e-6 * max_c,
            "C: {worst_c:e} of {max_c:e}"
        );
        // pressure derivative of the momentum remainder is −Cᵀ
        let hp = 1.0;
        for m in 0..3 {
            let (mut pp, mut pm) = (p, p);
            pp[m] += hp;
            pm[m] -= hp;
            let (rp, _) = svk_remainder_p2(&qps, shear, &u, &pp);
            let (rm, _) = svk_remainder_p2(&qps, shear, &u, &pm);
            for i in 0..12 {
                let fd = (rp[i] - rm[i]) / (2.0 * hp);
                assert!(
                    (fd + tan.coupling[m][i]).abs() < 1e-7 * max_c,
                    "∂N/∂p[{i}][{m}]: {fd:e} vs {:e}",
                    -tan.coupling[m][i]
                );
            }
        }
    }

    /// The tangent is symmetric (a hyperelastic energy) and vanishes in the
    /// reference state (the remainders are quadratic and higher).
    #[test]
    fn tangent_is_symmetric_and_zero_at_rest() {
        let qps = element();
        let (u, p) = state();
        let tan = svk_tangent_p2(&qps, 3.0e5, &u, &p);
        let max = tan
            .stiffness
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..12 {
            for j in 0..12 {
                let d = (tan.stiffness[i][j] - tan.stiffness[j][i]).abs();
                assert!(d < 1e-12 * max, "K_N[{i}][{j}] asymmetric by {d:e}");
            }
        }
        let rest = svk_tangent_p2(&qps, 3.0e5, &[0.0; 12], &[0.0; 3]);
        assert!(rest.stiffness.iter().flatten().all(|&x| x == 0.0));
        assert!(rest.coupling.iter().flatten().all(|&x| x == 0.0));
    }
}
