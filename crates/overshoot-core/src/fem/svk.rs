//! St. Venant–Kirchhoff (plane strain) as a remainder on top of the mixed
//! linear elasticity of the FSI solver.
//!
//! With `H = ∇u`, `F = I + H`, Green strain `E = ε + ½HᵀH` and
//! `S = 2G E + λ tr(E) I`, the first Piola stress is `P = F S`. The mixed
//! model keeps the pressure unknown as the volumetric stress, now of the
//! Green strain: `p = −λ tr E`, so `S = 2G E − p I` exactly (no λ left in
//! the stress). Against the linear mixed model (`σ_lin = 2G ε − p I`,
//! `p = −λ tr ε`) the remainders are
//!
//! ```text
//! momentum:   N(H, p) = P − σ_lin = G HᵀH + H S,   S = 2G ε + G HᵀH − p I
//! constraint: tr E − tr ε = ½ |H|²   (so −∫ q (∇·u + ½|H|²) − ∫ q p/λ = 0)
//! ```
//!
//! Keeping `λ` out of the explicit stress matters: the earlier form
//! `N ∋ (λ/2)|H|² I` made the lagged remainder's stiffness λ|H| — for
//! ν = 0.49 (λ = 49 G) comparable to the implicit G at 2 % strain — and the
//! porcine run diverged within 13 steps. In the mixed form the remainder's
//! stiffness is `O(G|H| + |p|)` and the incompressibility stays implicit.
//!
//! [`svk_remainder_p2`] integrates `∫ N : ∇φ_a e_c` and `∫ ψ_k ½|H|²` over
//! one element. Both are quadratic and higher in `H`: zero for `u = 0`, and
//! for a rigid rotation `u = (R − I)x` (E = 0, so p = 0) the momentum
//! remainder cancels the spurious linear stress exactly (`P = 0`) and the
//! constraint remainder cancels the spurious `∇·u`. Units: stresses in Pa,
//! the force vector in N/m, the constraint vector in m.

use super::element::QuadPoint;
use super::local::eval_vector;

/// `N(H, p)` of the module doc (Pa), `n[c][d]` = row `c`, column `d`;
/// `p` the mixed pressure `−λ tr E`.
pub fn svk_remainder_stress(h: [[f64; 2]; 2], p: f64, shear: f64) -> [[f64; 2]; 2] {
    let mut hth = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            hth[i][j] = h[0][i] * h[0][j] + h[1][i] * h[1][j];
        }
    }
    let mut s = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let eps = 0.5 * (h[i][j] + h[j][i]);
            s[i][j] = 2.0 * shear * eps + shear * hth[i][j] - if i == j { p } else { 0.0 };
        }
    }
    let mut n = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let hs = h[i][0] * s[0][j] + h[i][1] * s[1][j];
            n[i][j] = shear * hth[i][j] + hs;
        }
    }
    n
}

/// The volumetric remainder `tr E − tr ε = ½|H|²`.
pub fn svk_volumetric_remainder(h: [[f64; 2]; 2]) -> f64 {
    0.5 * (h[0][0].powi(2) + h[0][1].powi(2) + h[1][0].powi(2) + h[1][1].powi(2))
}

/// Both remainders on one element: `∫ N(∇u, p) : ∇φ_a e_c` (12 velocity
/// entries, N/m) and `∫ ψ_k ½|∇u|²` (3 pressure entries, m); `u` the local
/// P2 displacement, `p` the local P1 solid pressure (`−λ tr E`).
pub fn svk_remainder_p2(
    qps: &[QuadPoint],
    shear: f64,
    u: &[f64; 12],
    p: &[f64; 3],
) -> ([f64; 12], [f64; 3]) {
    let mut r = [0.0; 12];
    let mut c = [0.0; 3];
    for q in qps {
        let (_, h) = eval_vector(q, u);
        let pq = p[0] * q.phi1[0] + p[1] * q.phi1[1] + p[2] * q.phi1[2];
        let n = svk_remainder_stress(h, pq, shear);
        for a in 0..6 {
            let g = q.dphi2[a];
            for k in 0..2 {
                r[k * 6 + a] += q.jxw * (n[k][0] * g[0] + n[k][1] * g[1]);
            }
        }
        let vol = svk_volumetric_remainder(h);
        for k in 0..3 {
            c[k] += q.jxw * q.phi1[k] * vol;
        }
    }
    (r, c)
}

/// `∫ G (E:E − ε:ε)` on one element (J/m): the stored energy of SVK
/// beyond the linear model's `∫ G ε:ε` (the volumetric part is the mixed
/// pressure's `p²/(2λ)` in both). Its rate is the power of the momentum
/// remainder plus the pressure's share of the constraint remainder, so the
/// energy budget closes with it.
pub fn svk_energy_remainder_p2(qps: &[QuadPoint], shear: f64, u: &[f64; 12]) -> f64 {
    let mut w = 0.0;
    for q in qps {
        let (_, h) = eval_vector(q, u);
        let mut ee = 0.0;
        let mut eps2 = 0.0;
        for i in 0..2 {
            for j in 0..2 {
                let eps = 0.5 * (h[i][j] + h[j][i]);
                let e = eps + 0.5 * (h[0][i] * h[0][j] + h[1][i] * h[1][j]);
                ee += e * e;
                eps2 += eps * eps;
            }
        }
        w += q.jxw * shear * (ee - eps2);
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn svk_piola(h: [[f64; 2]; 2], shear: f64, lambda: f64) -> [[f64; 2]; 2] {
        let f = [[1.0 + h[0][0], h[0][1]], [h[1][0], 1.0 + h[1][1]]];
        let mut e = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let ftf = f[0][i] * f[0][j] + f[1][i] * f[1][j];
                e[i][j] = 0.5 * (ftf - if i == j { 1.0 } else { 0.0 });
            }
        }
        let tr = e[0][0] + e[1][1];
        let s = |i: usize, j: usize| 2.0 * shear * e[i][j] + if i == j { lambda * tr } else { 0.0 };
        let mut p = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                p[i][j] = f[i][0] * s(0, j) + f[i][1] * s(1, j);
            }
        }
        p
    }

    /// `σ_lin + N` equals the SVK first Piola stress computed from
    /// `F = I + H` directly, for a large general `H` (40 % stretch, shear).
    #[test]
    fn remainder_plus_linear_is_svk_piola() {
        let (g, l) = (3.0e5, 1.5e7);
        let h = [[0.4, -0.25], [0.15, -0.1]];
        let p = -l * (h[0][0] + h[1][1] + svk_volumetric_remainder(h));
        let n = svk_remainder_stress(h, p, g);
        let exact = svk_piola(h, g, l);
        for i in 0..2 {
            for j in 0..2 {
                let lin = g * (h[i][j] + h[j][i]) - if i == j { p } else { 0.0 };
                let err = (lin + n[i][j] - exact[i][j]).abs();
                assert!(
                    err < 1e-9 * l,
                    "P[{i}][{j}]: {} vs {}",
                    lin + n[i][j],
                    exact[i][j]
                );
            }
        }
    }

    /// A rigid rotation by 30°: SVK is stress-free, the linear model is not
    /// (its spurious stress is `2G ε`, here 0.27 G on the diagonal).
    #[test]
    fn rigid_rotation_is_stress_free() {
        let (g, l) = (3.0e5, 1.5e7);
        let (s, c) = 30f64.to_radians().sin_cos();
        let h = [[c - 1.0, -s], [s, c - 1.0]];
        // E = 0: the mixed pressure −λ tr E vanishes, tr ε does not
        let tr_e = h[0][0] + h[1][1] + svk_volumetric_remainder(h);
        assert!(tr_e.abs() < 1e-15 && (h[0][0] + h[1][1]).abs() > 0.2);
        let p = -l * tr_e;
        let n = svk_remainder_stress(h, p, g);
        for i in 0..2 {
            for j in 0..2 {
                let lin = g * (h[i][j] + h[j][i]) - if i == j { p } else { 0.0 };
                assert!(
                    (lin + n[i][j]).abs() < 1e-9 * g,
                    "{i}{j}: {}",
                    lin + n[i][j]
                );
                if i == j {
                    assert!(lin.abs() > 0.1 * g, "linear stress should be spurious here");
                }
            }
        }
    }
}
