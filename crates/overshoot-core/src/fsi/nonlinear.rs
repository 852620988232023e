//! Geometric nonlinearity (St. Venant–Kirchhoff, `F = I + ∇u`) as a
//! remainder on the linear matrix, in the mixed form of
//! [`crate::fem::svk`]: the solid pressure unknown becomes `p = −λ tr E`
//! (Green strain), so the momentum remainder `N = P − σ_lin` has no λ term
//! and the constraint rows get `∫ ψ ½|∇u|²`. Each step adds
//! `−∫ N(u*, p*) : ∇w` to the momentum right-hand side and
//! `∫ ψ ½|∇u*|² / (θ²Δt)` to the solid pressure rows, at `u* = uⁿ + θΔt v*`
//! (the extrapolated θ-point) and `p*` the last θ-point pressure, then
//! corrects both at the new θ-point by modified Newton iterations
//! (`svk_newton`) whose matrix carries the consistent tangent
//! [`SvkTangent`] (geometric stiffness of the current stress, material
//! stiffness of the rotated strain, pressure coupling — from
//! [`crate::fem::svk_tangent`]). The energy budget's elastic energy adds
//! the SVK energy beyond the linear one, `∫ G (E:E − ε:ε)`
//! ([`svk_energy_remainder`]), whose rate is the remainders' power, so the
//! budget closes with the switch on to the Newton tolerance (3.7·10⁻⁶ on
//! the swinging CSM flag).
//!
//! Verified on Turek–Hron CSM1 (a flag bent by gravity to a tip rotation
//! of ≈ 0.3 rad): tip `u_x`, `u_y` within 0.36 / 0.20 % of the published
//! values on 40 × 4 cells, 0.08 / 0.05 % on 80 × 8
//! ([`super::benchmarks::turek_hron_csm`]).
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
use crate::fem::svk::{svk_energy_remainder_p2, svk_remainder_p2};
use crate::fem::svk_tangent::{SvkElementTangent, svk_tangent_p2};

/// The assembled St. Venant–Kirchhoff remainders of one state.
#[derive(Clone, Debug)]
pub struct SvkRemainder {
    /// `∫ N(∇u, p) : ∇φ` per velocity unknown (`2 n_v`, N/m).
    pub force: Vec<f64>,
    /// `∫ ψ ½|∇u|²` per pressure unknown (`n_p`, m; zero on fluid pressures).
    pub constraint: Vec<f64>,
}

/// Calls `f(triangle, shear modulus, its solid pressure dofs, its
/// quadrature points)` for every solid triangle (all of which carry the
/// mixed pressure).
fn for_each_solid_element(
    ops: &Operators,
    mut f: impl FnMut(usize, f64, [usize; 3], &[crate::fem::element::QuadPoint]),
) -> Result<(), FsiError> {
    for t in 0..ops.elem.len() {
        let ElemMaterial::Solid { shear_pa, .. } = ops.elem[t] else {
            continue;
        };
        let Some(pd) = ops.pspace.elem_dofs[t] else {
            continue;
        };
        f(t, shear_pa, pd, &ops.qps(t)?);
    }
    Ok(())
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
    for_each_solid_element(ops, |t, shear_pa, pd, qps| {
        let idx: [usize; 12] = std::array::from_fn(|l| ops.vidx(t, l));
        let ul = idx.map(|i| u[i]);
        let pl = pd.map(|k| p[k]);
        let (r, c) = svk_remainder_p2(qps, shear_pa, &ul, &pl);
        for l in 0..12 {
            force[idx[l]] += r[l];
        }
        for k in 0..3 {
            constraint[pd[k]] += c[k];
        }
    })?;
    Ok(SvkRemainder { force, constraint })
}

/// `∫ G (E:E − ε:ε)` over every solid triangle (J/m): the SVK stored
/// energy beyond the linear one, for the energy budget.
pub fn svk_energy_remainder(ops: &Operators, u: &[f64]) -> Result<f64, FsiError> {
    let mut w = 0.0;
    for_each_solid_element(ops, |t, shear_pa, _, qps| {
        let ul: [f64; 12] = std::array::from_fn(|l| u[ops.vidx(t, l)]);
        w += svk_energy_remainder_p2(qps, shear_pa, &ul);
    })?;
    Ok(w)
}

/// The consistent tangent of both remainders at one state, over every
/// solid triangle, as the term `T` it adds to the step matrix
/// ([`crate::fem::svk_tangent`]): with the θ-point displacement
/// `u_θ = … + θ²Δt v¹`, the momentum rows get `θ²Δt K_N` on the velocity
/// columns and `−Cᵀ` on the solid pressure columns, the solid pressure rows
/// (scaled by `1/(θ²Δt)` like the linear constraint) `−C` on the velocity
/// columns — symmetric, like the linear saddle point. Rows and columns of
/// prescribed unknowns are left out: the step keeps the linear lift, and
/// Newton increments vanish there.
#[derive(Clone, Debug)]
pub struct SvkTangent {
    elems: Vec<(usize, SvkElementTangent)>,
    /// `θ²Δt` (s): θ-point displacement per new velocity.
    u_per_v_s: f64,
}

impl SvkTangent {
    /// The tangent at displacement `u` and pressure unknowns `p` (solid
    /// dofs used) for a step of `dt_s` with parameter `theta`.
    pub fn at(
        ops: &Operators,
        u: &[f64],
        p: &[f64],
        dt_s: f64,
        theta: f64,
    ) -> Result<Self, FsiError> {
        let mut elems = Vec::new();
        for_each_solid_element(ops, |t, shear_pa, pd, qps| {
            let ul: [f64; 12] = std::array::from_fn(|l| u[ops.vidx(t, l)]);
            let pl = pd.map(|k| p[k]);
            elems.push((t, svk_tangent_p2(qps, shear_pa, &ul, &pl)));
        })?;
        Ok(Self {
            elems,
            u_per_v_s: theta * theta * dt_s,
        })
    }

    /// Every entry `(row, column, value)` of `T` between free unknowns
    /// (duplicates to be summed by the caller).
    pub fn for_each_entry(&self, ops: &Operators, mut put: impl FnMut(usize, usize, f64)) {
        let n_v2 = 2 * ops.n_v;
        for (t, e) in &self.elems {
            let idx: [usize; 12] = std::array::from_fn(|l| ops.vidx(*t, l));
            let pd = ops.pspace.elem_dofs[*t].expect("solid element has pressure dofs");
            for i in 0..12 {
                if ops.is_fixed_unknown(idx[i]) {
                    continue;
                }
                for j in 0..12 {
                    if !ops.is_fixed_unknown(idx[j]) {
                        put(idx[i], idx[j], self.u_per_v_s * e.stiffness[i][j]);
                    }
                }
            }
            for m in 0..3 {
                let r = n_v2 + pd[m];
                if ops.is_fixed_unknown(r) {
                    continue;
                }
                for j in 0..12 {
                    if !ops.is_fixed_unknown(idx[j]) {
                        put(r, idx[j], -e.coupling[m][j]);
                        put(idx[j], r, -e.coupling[m][j]);
                    }
                }
            }
        }
    }

    /// `T x` (length of `x`, the step system's unknowns): the same entries
    /// as [`for_each_entry`](Self::for_each_entry), as dense element
    /// products (a Newton correction needs one per iteration).
    pub fn apply(&self, ops: &Operators, x: &[f64]) -> Vec<f64> {
        let n_v2 = 2 * ops.n_v;
        let free = |i: usize| (!ops.is_fixed_unknown(i)).then_some(i);
        let mut y = vec![0.0; x.len()];
        for (t, e) in &self.elems {
            let idx: [Option<usize>; 12] = std::array::from_fn(|l| free(ops.vidx(*t, l)));
            let pd = ops.pspace.elem_dofs[*t].expect("solid element has pressure dofs");
            let pidx: [Option<usize>; 3] = std::array::from_fn(|m| free(n_v2 + pd[m]));
            let xv = idx.map(|i| i.map_or(0.0, |i| x[i]));
            let xp = pidx.map(|i| i.map_or(0.0, |i| x[i]));
            for (a, ia) in idx.iter().enumerate() {
                let Some(ia) = *ia else { continue };
                let k: f64 = (0..12).map(|b| e.stiffness[a][b] * xv[b]).sum();
                let c: f64 = (0..3).map(|m| e.coupling[m][a] * xp[m]).sum();
                y[ia] += self.u_per_v_s * k - c;
            }
            for (m, im) in pidx.iter().enumerate() {
                let Some(im) = *im else { continue };
                let c: f64 = (0..12).map(|b| e.coupling[m][b] * xv[b]).sum();
                y[im] -= c;
            }
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::test_meshes;
    use crate::fsi::params::{FsiParams, Material, RegionParams, TimeParams};
    use crate::fsi::{FsiSolver, RotationProfile};
    use crate::mesh::RegionKind;

    /// A 2 × 1 mm solid block of 4 × 3 cells, SVK on, with the given
    /// boundary conditions (none: free).
    fn block(
        poisson: f64,
        dt_s: f64,
        theta: f64,
        boundary_conditions: Vec<crate::fsi::params::BoundaryCondition>,
    ) -> FsiSolver {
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
                    poisson,
                    density_kg_m3: 1000.0,
                },
            }],
            rotation: RotationProfile::None,
            time: TimeParams {
                dt_s,
                end_s: dt_s,
                output_interval_s: dt_s,
                theta,
            },
            geometric_nonlinearity: true,
            boundary_conditions,
            ..Default::default()
        };
        FsiSolver::new(&mesh, params).unwrap()
    }

    fn clamped_block(dt_s: f64, theta: f64) -> FsiSolver {
        let clamp = crate::fsi::params::BoundaryCondition::NoSlip {
            boundary: "left".into(),
        };
        block(0.45, dt_s, theta, vec![clamp])
    }

    /// The step system's nonlinear part `g(x) = (−N, ½|∇u|²/(θ²Δt))` at the
    /// θ-point of `x = (v¹, p)` (u = 0, v = 0 before the step).
    fn g_of(ops: &Operators, x: &[f64], dt: f64, th: f64) -> Vec<f64> {
        let n_v2 = 2 * ops.n_v;
        let u_th: Vec<f64> = x[..n_v2].iter().map(|v| th * th * dt * v).collect();
        let r = svk_remainder_forces(ops, &u_th, &x[n_v2..]).unwrap();
        let mut g: Vec<f64> = r.force.iter().map(|f| -f).collect();
        g.extend(r.constraint.iter().map(|c| c / (th * th * dt)));
        g
    }

    /// The assembled tangent is `−∂g/∂x` on the free rows and columns, by
    /// central differences at a large state (20 % strains, a rotation,
    /// pressures of order G), and it is symmetric.
    #[test]
    fn assembled_tangent_is_minus_the_derivative_of_the_step_remainders() {
        let (dt, th) = (1e-3, 0.6);
        let solver = clamped_block(dt, th);
        let ops = &solver.ops;
        let (n_v, n) = (ops.n_v, ops.n());
        let scale_v = 0.3 / (th * th * dt); // ∇u ~ 0.3 over the 2 mm block
        let mut x = vec![0.0; n];
        for (d, c) in ops.vspace.dof_coords.iter().enumerate() {
            let (xm, ym) = (c[0] / 2e-3, c[1] / 1e-3);
            x[d] = scale_v * 1e-3 * (0.4 * xm * ym - 0.2 * ym * ym);
            x[n_v + d] = scale_v * 1e-3 * (0.5 * xm * xm + 0.1 * xm * ym);
        }
        for k in 0..ops.n_p {
            x[2 * n_v + k] = 2e5 * ((k % 5) as f64 - 2.0);
        }
        for i in 0..n {
            if ops.is_fixed_unknown(i) {
                x[i] = 0.0;
            }
        }
        let u_th: Vec<f64> = x[..2 * n_v].iter().map(|v| th * th * dt * v).collect();
        let t = SvkTangent::at(ops, &u_th, &x[2 * n_v..], dt, th).unwrap();
        // a direction on the free unknowns
        let dir: Vec<f64> = (0..n)
            .map(|i| {
                if ops.is_fixed_unknown(i) {
                    0.0
                } else if i < 2 * n_v {
                    scale_v * 1e-4 * (((i * 13) % 7) as f64 - 3.0) / 3.0
                } else {
                    1e5 * (((i * 5) % 3) as f64 - 1.0)
                }
            })
            .collect();
        let td = t.apply(ops, &dir);
        let h = 1e-4;
        let xp: Vec<f64> = x.iter().zip(&dir).map(|(a, d)| a + h * d).collect();
        let xm: Vec<f64> = x.iter().zip(&dir).map(|(a, d)| a - h * d).collect();
        let (gp, gm) = (g_of(ops, &xp, dt, th), g_of(ops, &xm, dt, th));
        let mut worst = [0.0f64; 2];
        let mut size = [0.0f64; 2];
        for i in 0..n {
            if ops.is_fixed_unknown(i) {
                continue;
            }
            let fd = -(gp[i] - gm[i]) / (2.0 * h);
            let b = usize::from(i >= 2 * n_v);
            worst[b] = worst[b].max((fd - td[i]).abs());
            size[b] = size[b].max(td[i].abs());
        }
        for b in 0..2 {
            assert!(
                size[b] > 0.0 && worst[b] < 1e-6 * size[b],
                "block {b}: {worst:?} of {size:?}"
            );
        }
        // the dense element products equal the entry list
        let mut by_entries = vec![0.0; n];
        t.for_each_entry(ops, |i, j, v| by_entries[i] += v * dir[j]);
        let gap = by_entries
            .iter()
            .zip(&td)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(gap < 1e-12 * size[0], "apply vs entries: {gap:e}");
        // symmetric: a · T b = b · T a
        let other: Vec<f64> = dir
            .iter()
            .enumerate()
            .map(|(i, d)| d * (1.0 + (i % 4) as f64))
            .collect();
        let to = t.apply(ops, &other);
        let ab: f64 = other.iter().zip(&td).map(|(a, b)| a * b).sum();
        let ba: f64 = dir.iter().zip(&to).map(|(a, b)| a * b).sum();
        assert!((ab - ba).abs() < 1e-10 * ab.abs(), "{ab:e} vs {ba:e}");
    }

    /// Assembled on a free solid square: for a 25° rigid rotation
    /// `u = (R − I)x` (E = 0, so the mixed pressure `p = −λ tr E` is 0), the
    /// linear internal force `K u` is spurious (nonzero) and the SVK
    /// remainder cancels it at every dof (P = 0); the constraint remainder
    /// cancels the spurious divergence `B u`.
    #[test]
    fn assembled_remainder_cancels_linear_force_under_rigid_rotation() {
        let solver = block(0.49, 1e-4, 0.5, Vec::new());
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
