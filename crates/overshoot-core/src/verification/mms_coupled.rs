//! A manufactured solution for a **coupled** fluid–solid problem: the unit
//! square split at x = ½ into a fluid half (left, μ = 1) and a solid half
//! (right, G = 2, λ = 20, ν ≈ 0.45), with the field continuous across the
//! interface and the tractions balanced there exactly, so no interface
//! source is needed — only body forces.
//!
//! ## Exact solution
//!
//! With `S = sin π·`, `C = cos π·`, the stream function `ψ = S(x)² S(y)⁴`
//! gives the divergence-free `w = (∂_y ψ, −∂_x ψ)`. On the solid side a
//! compressible, shear-correcting part `h = φ(x) (b(y), c(y))` is added,
//! `φ = (x − ½)(1 − x)` (zero on the interface and at x = 1), `b = S(y)²`,
//! `c = 2(μ − G)/G · s(y)` with `s(y) = 12π² S²C² − 2π² S⁴` the fluid
//! shear rate `∂_y w_x + ∂_x w_y` on x = ½. The solution is linear in time,
//!
//! ```text
//! v(x, t) = V(x),   u_solid(x, t) = t V(x),   V = w (fluid),  w + h (solid)
//! p_fluid = −(G + λ/2) S(y)² + C(x) C(y),      p_solid = −λ ∇·(t V)
//! ```
//!
//! On x = ½ (normal e_x): `∂_x w_x = 0`, so the fluid traction is
//! `(−p_f, μ s)`; the solid's at t = 1 is `((2G + λ) φ'(½) b, G (s + φ'(½) c))
//! = ((G + λ/2) S², μ s)` — equal. All boundaries are no-slip (V = 0 there).
//!
//! ## Discrete problem
//!
//! One θ = 1 step with Δt = 1 from `v⁰ = I_h V`, `u⁰ = 0` reaches t = 1;
//! backward Euler is exact for fields linear in time, so the step is the
//! spatial discretisation of `−∇·σ = f` with `u¹ = V` in the solid and
//! the steady Stokes problem in the fluid, coupled through the single
//! velocity field and the weak-form traction balance. The body forces
//! `f_fluid = −μ ΔV + ∇p_f` and `f_solid = −G ΔV − (G + λ) ∇∇·V` come from
//! exact second derivatives ([`super::jet`]). Taylor–Hood theory:
//! ‖v − v_h‖ = O(h³), ‖p − p_h‖ = O(h²) (per pressure group).

use std::f64::consts::PI;

use super::jet::Jet;
use crate::fem::test_meshes;
use crate::fsi::error::FsiError;
use crate::fsi::params::{BoundaryCondition, FsiParams, Material, RegionParams, TimeParams};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::solver::FsiSolver;
use crate::mesh::RegionKind;

/// Fluid viscosity μ (Pa·s), solid shear modulus G and Lamé λ (Pa).
pub const MU: f64 = 1.0;
pub const SHEAR_G: f64 = 2.0;
pub const LAMBDA: f64 = 20.0;

fn in_solid(p: [f64; 2]) -> bool {
    p[0] > 0.5
}

/// Exact V (components as jets) at `p`, on the side given by `solid`.
fn velocity(p: [f64; 2], solid: bool) -> [Jet; 2] {
    let (x, y) = (Jet::coordinate(p, 0), Jet::coordinate(p, 1));
    let (sx, cx) = ((x * PI).sin(), (x * PI).cos());
    let (sy, cy) = ((y * PI).sin(), (y * PI).cos());
    let sy2 = sy * sy;
    // ψ = S(x)² g(y), g = S(y)⁴: w = (S(x)² g', −2π S(x) C(x) g)
    let g = sy2 * sy2;
    let dg = sy2 * sy * cy * (4.0 * PI);
    let mut v = [sx * sx * dg, -(sx * cx * g) * (2.0 * PI)];
    if solid {
        let phi = (x - Jet::constant(0.5)) * (Jet::constant(1.0) - x);
        let shear = sy2 * cy * cy * (12.0 * PI * PI) - sy2 * sy2 * (2.0 * PI * PI);
        let c = shear * (2.0 * (MU - SHEAR_G) / SHEAR_G);
        v[0] = v[0] + phi * sy2;
        v[1] = v[1] + phi * c;
    }
    v
}

/// Exact V at `p`.
pub fn exact_velocity(p: [f64; 2]) -> [f64; 2] {
    let v = velocity(p, in_solid(p));
    [v[0].v, v[1].v]
}

/// Exact pressure at `p` (fluid or solid group), t = 1.
pub fn exact_pressure(p: [f64; 2], solid: bool) -> f64 {
    if solid {
        let v = velocity(p, true);
        -LAMBDA * (v[0].g[0] + v[1].g[1])
    } else {
        fluid_pressure(p).v
    }
}

fn fluid_pressure(p: [f64; 2]) -> Jet {
    let (x, y) = (Jet::coordinate(p, 0), Jet::coordinate(p, 1));
    let sy = (y * PI).sin();
    sy * sy * -(SHEAR_G + 0.5 * LAMBDA) + (x * PI).cos() * (y * PI).cos()
}

/// Manufactured body force (N/m³) in region 0 (fluid) or 1 (solid).
pub fn body_force(p: [f64; 2], region: usize) -> [f64; 2] {
    let solid = region == 1;
    let v = velocity(p, solid);
    if solid {
        let grad_div = [v[0].h[0][0] + v[1].h[1][0], v[0].h[0][1] + v[1].h[1][1]];
        [
            -SHEAR_G * v[0].laplacian() - (SHEAR_G + LAMBDA) * grad_div[0],
            -SHEAR_G * v[1].laplacian() - (SHEAR_G + LAMBDA) * grad_div[1],
        ]
    } else {
        let q = fluid_pressure(p);
        [
            -MU * v[0].laplacian() + q.g[0],
            -MU * v[1].laplacian() + q.g[1],
        ]
    }
}

/// Errors on an `n × n` mesh (n even): `(h, ‖v − v_h‖_L2, ‖p − p_h‖_L2)`
/// with the pressure error summed over both groups (no constant removed:
/// the compressible solid fixes the fluid pressure level).
pub fn errors(n: usize) -> Result<(f64, f64, f64), FsiError> {
    let mesh = test_meshes::rectangle(
        n,
        n,
        1.0,
        1.0,
        vec![
            test_meshes::region("fluid", RegionKind::Fluid),
            test_meshes::region("solid", RegionKind::Solid),
        ],
        |c| usize::from(in_solid(c)),
    );
    let nu = LAMBDA / (2.0 * (LAMBDA + SHEAR_G));
    let params = FsiParams {
        regions: vec![
            RegionParams {
                region: "fluid".into(),
                material: Material::Fluid {
                    density_kg_m3: 1.0,
                    viscosity_pa_s: MU,
                },
            },
            RegionParams {
                region: "solid".into(),
                material: Material::Solid {
                    young_pa: 2.0 * SHEAR_G * (1.0 + nu),
                    poisson: nu,
                    density_kg_m3: 1.0,
                },
            },
        ],
        rotation: RotationProfile::None,
        time: TimeParams {
            dt_s: 1.0,
            end_s: 1.0,
            output_interval_s: 1.0,
            theta: 1.0,
        },
        iop_pa: 0.0,
        boundary_conditions: ["bottom", "right", "top", "left"]
            .iter()
            .map(|b| BoundaryCondition::NoSlip {
                boundary: b.to_string(),
            })
            .collect(),
        energy_growth_limit: 1e300,
        ..Default::default()
    };
    let mut s = FsiSolver::new(&mesh, params)?;
    // v⁰ = I_h V (the P2 interpolant; u⁰ = 0)
    let n_v = s.ops.n_v;
    let dof_side = dof_sides(&s);
    for (d, x) in s.ops.vspace.dof_coords.clone().iter().enumerate() {
        let v = velocity(*x, dof_side[d]);
        s.state.v[d] = v[0].v;
        s.state.v[n_v + d] = v[1].v;
    }
    s.state.v_prev = s.state.v.clone();
    s.set_extra_load(Box::new(|_, x, region| body_force(x, region)));
    s.step()?;
    let ops = &s.ops;
    let (mut ev, mut ep) = (0.0, 0.0);
    for t in 0..mesh.triangles.len() {
        let solid = mesh.triangle_region[t] == 1;
        let d = ops.vspace.elem_dofs[t];
        let pd = ops.pspace.elem_dofs[t].expect("pressure dofs");
        for q in &ops.qps(t)? {
            let mut vh = [0.0; 2];
            for a in 0..6 {
                vh[0] += q.phi2[a] * s.state.v[d[a]];
                vh[1] += q.phi2[a] * s.state.v[n_v + d[a]];
            }
            let ve = velocity(q.x, solid);
            ev += q.jxw * ((vh[0] - ve[0].v).powi(2) + (vh[1] - ve[1].v).powi(2));
            let ph: f64 = (0..3).map(|k| q.phi1[k] * s.state.p[pd[k]]).sum();
            ep += q.jxw * (ph - exact_pressure(q.x, solid)).powi(2);
        }
    }
    Ok((1.0 / n as f64, ev.sqrt(), ep.sqrt()))
}

/// `true` for P2 dofs inside the solid half (interface dofs: either side
/// gives the same value, since φ(½) = 0).
fn dof_sides(s: &FsiSolver) -> Vec<bool> {
    s.ops
        .vspace
        .dof_coords
        .iter()
        .map(|x| in_solid(*x))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verification::mms::orders;

    #[test]
    fn tractions_balance_on_the_interface() {
        for y in [0.1, 0.37, 0.8] {
            let p = [0.5, y];
            let (f, s) = (velocity(p, false), velocity(p, true));
            // continuity
            assert!((f[0].v - s[0].v).abs() < 1e-14 && (f[1].v - s[1].v).abs() < 1e-14);
            // σ n with n = e_x: fluid (2μ ∂x vx − p, μ(∂y vx + ∂x vy)), solid at t = 1
            let pf = fluid_pressure(p).v;
            let tf = [2.0 * MU * f[0].g[0] - pf, MU * (f[0].g[1] + f[1].g[0])];
            let div = s[0].g[0] + s[1].g[1];
            let ts = [
                2.0 * SHEAR_G * s[0].g[0] + LAMBDA * div,
                SHEAR_G * (s[0].g[1] + s[1].g[0]),
            ];
            assert!(
                (tf[0] - ts[0]).abs() < 1e-12 && (tf[1] - ts[1]).abs() < 1e-12,
                "y {y}: fluid {tf:?} vs solid {ts:?}"
            );
            // the shear is not trivially zero and the materials differ
            assert!(tf[1].abs() > 0.1 && tf[0].abs() > 0.1, "{tf:?}");
        }
        // fluid part divergence-free, no-slip on the walls
        let f = velocity([0.3, 0.6], false);
        assert!((f[0].g[0] + f[1].g[1]).abs() < 1e-12);
        for p in [[0.0, 0.4], [1.0, 0.4], [0.7, 0.0], [0.2, 1.0]] {
            let v = exact_velocity(p);
            assert!(v[0].abs() < 1e-12 && v[1].abs() < 1e-12, "{p:?}: {v:?}");
        }
    }

    /// Issue 3: coupled MMS, observed orders within 0.2 of theory
    /// (velocity 3 in L2; pressure at least 2).
    #[test]
    fn coupled_fluid_solid_orders() {
        let runs: Vec<(f64, f64, f64)> = [8, 16, 32].iter().map(|&n| errors(n).unwrap()).collect();
        let ov = orders(&runs.iter().map(|r| (r.0, r.1)).collect::<Vec<_>>());
        let op = orders(&runs.iter().map(|r| (r.0, r.2)).collect::<Vec<_>>());
        eprintln!("coupled MMS: {runs:?}\n  velocity orders {ov:?}, pressure orders {op:?}");
        let (v_last, p_last) = (ov[ov.len() - 1], op[op.len() - 1]);
        assert!((v_last - 3.0).abs() < 0.2, "velocity order {v_last}");
        assert!(p_last > 1.8, "pressure order {p_last}");
    }
}
