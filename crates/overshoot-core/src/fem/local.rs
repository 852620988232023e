//! Local (element) matrices and vectors for P2 vectors and P1 scalars.
//!
//! Vector unknowns are ordered by component inside an element:
//! local index `c·6 + a` is component `c` (0 = x, 1 = y) of P2 node `a`.
//! Every routine integrates with the quadrature points it is given.

use super::element::QuadPoint;

/// `M_ab = ∫ k φ_a φ_b` (scalar P2 mass).
pub fn mass_p2(qps: &[QuadPoint], k: f64) -> [[f64; 6]; 6] {
    let mut m = [[0.0; 6]; 6];
    for q in qps {
        let w = k * q.jxw;
        for a in 0..6 {
            for b in 0..6 {
                m[a][b] += w * q.phi2[a] * q.phi2[b];
            }
        }
    }
    m
}

/// `A_(ca)(db) = ∫ 2k ε(φ_a e_c) : ε(φ_b e_d) = ∫ k (δ_cd ∇φ_a·∇φ_b + ∂_d φ_a ∂_c φ_b)`.
///
/// With `k = μ` it is the viscous operator of `σ = 2μ ε(v)`; with `k = G`
/// the shear part of linear elasticity.
pub fn strain_p2(qps: &[QuadPoint], k: f64) -> [[f64; 12]; 12] {
    let mut m = [[0.0; 12]; 12];
    for q in qps {
        let w = k * q.jxw;
        for a in 0..6 {
            let ga = q.dphi2[a];
            for b in 0..6 {
                let gb = q.dphi2[b];
                let dot = ga[0] * gb[0] + ga[1] * gb[1];
                for c in 0..2 {
                    for d in 0..2 {
                        let delta = if c == d { dot } else { 0.0 };
                        m[c * 6 + a][d * 6 + b] += w * (delta + ga[d] * gb[c]);
                    }
                }
            }
        }
    }
    m
}

/// `G_(ca)(db) = ∫ s δ_cd (t·∇φ_a)(t·∇φ_b)`: the initial-stress
/// (geometric) stiffness `∫ σ₀ : (∇wᵀ∇u)` of a uniaxial pre-stress
/// `σ₀ = s t⊗t` along the unit direction `t` (a taut fibre).
pub fn fibre_tension_p2(qps: &[QuadPoint], s: f64, t: [f64; 2]) -> [[f64; 12]; 12] {
    let mut m = [[0.0; 12]; 12];
    for q in qps {
        let w = s * q.jxw;
        for a in 0..6 {
            let ga = q.dphi2[a];
            let ta = t[0] * ga[0] + t[1] * ga[1];
            for b in 0..6 {
                let gb = q.dphi2[b];
                let dot = w * ta * (t[0] * gb[0] + t[1] * gb[1]);
                m[a][b] += dot;
                m[6 + a][6 + b] += dot;
            }
        }
    }
    m
}

/// `B_(k)(ca) = ∫ ψ_k ∂_c φ_a` (P1 pressure × divergence of P2 velocity).
pub fn div_p2p1(qps: &[QuadPoint]) -> [[f64; 12]; 3] {
    let mut m = [[0.0; 12]; 3];
    for q in qps {
        for k in 0..3 {
            let w = q.jxw * q.phi1[k];
            for a in 0..6 {
                for c in 0..2 {
                    m[k][c * 6 + a] += w * q.dphi2[a][c];
                }
            }
        }
    }
    m
}

/// `∫ k ψ_i ψ_j` (P1 mass).
pub fn mass_p1(qps: &[QuadPoint], k: f64) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for q in qps {
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += k * q.jxw * q.phi1[i] * q.phi1[j];
            }
        }
    }
    m
}

/// `∫ f(x) · φ_a e_c`.
pub fn load_p2(qps: &[QuadPoint], f: impl Fn([f64; 2]) -> [f64; 2]) -> [f64; 12] {
    let mut r = [0.0; 12];
    for q in qps {
        let fx = f(q.x);
        for a in 0..6 {
            r[a] += q.jxw * fx[0] * q.phi2[a];
            r[6 + a] += q.jxw * fx[1] * q.phi2[a];
        }
    }
    r
}

/// Value and gradient of a local P2 vector field at a quadrature point:
/// `(v, ∇v)` with `grad[c][d] = ∂_d v_c`.
pub fn eval_vector(q: &QuadPoint, v: &[f64; 12]) -> ([f64; 2], [[f64; 2]; 2]) {
    let mut val = [0.0; 2];
    let mut grad = [[0.0; 2]; 2];
    for a in 0..6 {
        for c in 0..2 {
            let va = v[c * 6 + a];
            val[c] += va * q.phi2[a];
            grad[c][0] += va * q.dphi2[a][0];
            grad[c][1] += va * q.dphi2[a][1];
        }
    }
    (val, grad)
}

/// `∫ k ((v·∇) v) · φ_a e_c` for the local field `v`.
pub fn convection_p2(qps: &[QuadPoint], k: f64, v: &[f64; 12]) -> [f64; 12] {
    let mut r = [0.0; 12];
    for q in qps {
        let (val, grad) = eval_vector(q, v);
        let adv = [
            val[0] * grad[0][0] + val[1] * grad[0][1],
            val[0] * grad[1][0] + val[1] * grad[1][1],
        ];
        for a in 0..6 {
            let w = k * q.jxw * q.phi2[a];
            r[a] += w * adv[0];
            r[6 + a] += w * adv[1];
        }
    }
    r
}

/// Newton linearisation of [`convection_p2`] about `w`:
/// `∫ k ((w·∇) δv + (δv·∇) w) · φ`, as a matrix acting on `δv`.
pub fn convection_jacobian_p2(qps: &[QuadPoint], k: f64, w: &[f64; 12]) -> [[f64; 12]; 12] {
    let mut m = [[0.0; 12]; 12];
    for q in qps {
        let (val, grad) = eval_vector(q, w);
        for a in 0..6 {
            let ta = k * q.jxw * q.phi2[a];
            for b in 0..6 {
                let adv_b = val[0] * q.dphi2[b][0] + val[1] * q.dphi2[b][1];
                for c in 0..2 {
                    // (w·∇)(φ_b e_c) · e_c
                    m[c * 6 + a][c * 6 + b] += ta * adv_b;
                    // ((φ_b e_d)·∇) w · e_c = φ_b ∂_d w_c
                    for d in 0..2 {
                        m[c * 6 + a][d * 6 + b] += ta * q.phi2[b] * grad[c][d];
                    }
                }
            }
        }
    }
    m
}
