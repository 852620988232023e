//! Geometric nonlinearity (St. Venant–Kirchhoff, `F = I + ∇u`) as an
//! explicit remainder on the linear matrix, in the mixed form of
//! [`crate::fem::svk`]: the solid pressure unknown becomes `p = −λ tr E`
//! (Green strain), so the momentum remainder `N = P − σ_lin` has no λ term
//! and the constraint rows get `∫ ψ ½|∇u|²`. Each step adds
//! `−∫ N(u*, p*) : ∇w` to the momentum right-hand side and
//! `∫ ψ ½|∇u*|² / (θ²Δt)` to the solid pressure rows, at `u* = uⁿ + θΔt v*`
//! (the extrapolated θ-point) and `p*` the last θ-point pressure, then
//! corrects both by Picard iterations at the new θ-point with the same
//! factorisation. The energy budget counts the momentum remainder's work
//! with the body work (the listed elastic energy stays the linear one), so
//! with the switch on it closes to the size of the neglected nonlinear
//! elastic energy only.
//!
//! IOP pre-stress: the solver computes perturbations from the IOP
//! equilibrium. The immersed lens and zonules carry a hydrostatic −IOP·I
//! pre-state whose geometric stiffness is cancelled by the follower IOP on
//! their wetted boundary (a uniform pressure on a closed body does no work
//! on any deformation that keeps its volume), so it is left out; the
//! membrane pre-stress of the cornea (IOP·R/t ≈ 44 kPa, 0.4 % of its 12
//! MPa modulus) is neglected.

use super::error::FsiError;
use super::operators::{ElemMaterial, Operators};
use crate::fem::svk::svk_remainder_p2;

/// The assembled St. Venant–Kirchhoff remainders of one state.
#[derive(Clone, Debug)]
pub struct SvkRemainder {
    /// `∫ N(∇u, p) : ∇φ` per velocity unknown (`2 n_v`, N/m).
    pub force: Vec<f64>,
    /// `∫ ψ ½|∇u|²` per pressure unknown (`n_p`, m; zero on fluid pressures).
    pub constraint: Vec<f64>,
}

/// Both remainders over every solid triangle: `u` the displacement
/// `[x, y]`, `p` the pressure unknowns (solid dofs used, `−λ tr E`).
pub fn svk_remainder_forces(
    ops: &Operators,
    u: &[f64],
    p: &[f64],
) -> Result<SvkRemainder, FsiError> {
    let mut force = vec![0.0; 2 * ops.n_v];
    let mut constraint = vec![0.0; ops.n_p];
    for t in 0..ops.elem.len() {
        let ElemMaterial::Solid { shear_pa, .. } = ops.elem[t] else {
            continue;
        };
        let Some(pd) = ops.pspace.elem_dofs[t] else {
            continue;
        };
        let qps = ops.qps(t)?;
        let idx: [usize; 12] = std::array::from_fn(|l| ops.vidx(t, l));
        let ul = idx.map(|i| u[i]);
        let pl = pd.map(|k| p[k]);
        let (r, c) = svk_remainder_p2(&qps, shear_pa, &ul, &pl);
        for l in 0..12 {
            force[idx[l]] += r[l];
        }
        for k in 0..3 {
            constraint[pd[k]] += c[k];
        }
    }
    Ok(SvkRemainder { force, constraint })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::test_meshes;
    use crate::fsi::params::{FsiParams, Material, RegionParams, TimeParams};
    use crate::fsi::{FsiSolver, RotationProfile};
    use crate::mesh::RegionKind;

    /// Assembled on a free solid square: for a 25° rigid rotation
    /// `u = (R − I)x` (E = 0, so the mixed pressure `p = −λ tr E` is 0), the
    /// linear internal force `K u` is spurious (nonzero) and the SVK
    /// remainder cancels it at every dof (P = 0); the constraint remainder
    /// cancels the spurious divergence `B u`.
    #[test]
    fn assembled_remainder_cancels_linear_force_under_rigid_rotation() {
        let mesh = test_meshes::rectangle(
            4,
            3,
            2e-3,
            1e-3,
            vec![test_meshes::region("block", RegionKind::Solid)],
            |_| 0,
        );
        let params = FsiParams {
            regions: vec![RegionParams {
                region: "block".into(),
                material: Material::Solid {
                    young_pa: 1.5e6,
                    poisson: 0.49,
                    density_kg_m3: 1000.0,
                },
            }],
            rotation: RotationProfile::None,
            time: TimeParams {
                dt_s: 1e-4,
                end_s: 1e-4,
                output_interval_s: 1e-4,
                theta: 0.5,
            },
            geometric_nonlinearity: true,
            ..Default::default()
        };
        let solver = FsiSolver::new(&mesh, params).unwrap();
        let ops = &solver.ops;
        let n_v = ops.n_v;
        let (s, c) = 25f64.to_radians().sin_cos();
        let mut u = vec![0.0; 2 * n_v];
        for (d, x) in ops.vspace.dof_coords.iter().enumerate() {
            u[d] = (c - 1.0) * x[0] - s * x[1];
            u[n_v + d] = s * x[0] + (c - 1.0) * x[1];
        }
        let p = vec![0.0; ops.n_p];
        let mut f = vec![0.0; 2 * n_v];
        ops.stiff.mul_vec(&u, &mut f);
        let lin_max = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let nl = svk_remainder_forces(ops, &u, &p).unwrap();
        let tot_max = f
            .iter()
            .zip(&nl.force)
            .fold(0.0f64, |m, (a, b)| m.max((a + b).abs()));
        assert!(lin_max > 1.0, "linear force should be spurious: {lin_max}");
        assert!(
            tot_max < 1e-9 * lin_max,
            "SVK total {tot_max:e} vs linear {lin_max:e}"
        );
        let mut bu = vec![0.0; ops.n_p];
        ops.div.mul_vec(&u, &mut bu);
        let div_max = bu.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let vol_max = bu
            .iter()
            .zip(&nl.constraint)
            .fold(0.0f64, |m, (a, b)| m.max((a + b).abs()));
        assert!(
            div_max > 1e-8,
            "linear divergence should be spurious: {div_max:e}"
        );
        assert!(
            vol_max < 1e-9 * div_max,
            "tr E {vol_max:e} vs linear div {div_max:e}"
        );
    }
}
