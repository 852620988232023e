//! Manufactured solutions on the unit square (homogeneous Dirichlet data).
//!
//! With `S(x) = sin πx`, `C(x) = cos πx`, the divergence-free field
//! `w = (π S(x)² sin 2πy, −π sin 2πx S(y)²)` (stream function
//! `S(x)² S(y)²`) has `Δw = (2π³ sin 2πy (2 cos 2πx − 1), −2π³ sin 2πx (2 cos 2πy − 1))`.
//!
//! * **Stokes** (steady, ρ = μ = 1): `v = w`, `p = C(x) C(y)`,
//!   `f = −μ Δv + ∇p`. Taylor–Hood theory: ‖v − v_h‖ = O(h³),
//!   ‖p − p_h‖ = O(h²).
//! * **Near-incompressible elasticity** (static, G = 1, λ = 10⁴, ν ≈ 0.49995):
//!   `u = w + g/λ`, `g = (S(x) S(y), 0)`, so `p = −λ ∇·u = −π C(x) S(y)` stays
//!   O(1) as λ → ∞; `f = −G(Δu + ∇∇·u) + ∇p`. Without locking the orders
//!   are the same (3 and 2) independently of λ.
//!
//! Both are solved by the transient solver with θ = 1 and a huge Δt, which
//! reduces one step to the steady (static) problem.

use std::f64::consts::PI;

use crate::fem::element::p2_values;
use crate::fem::test_meshes;
use crate::fsi::error::FsiError;
use crate::fsi::params::{BoundaryCondition, FsiParams, Material, RegionParams, TimeParams};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::solver::FsiSolver;
use crate::mesh::RegionKind;

fn w(x: [f64; 2]) -> [f64; 2] {
    let (sx, sy) = ((PI * x[0]).sin(), (PI * x[1]).sin());
    [
        PI * sx * sx * (2.0 * PI * x[1]).sin(),
        -PI * (2.0 * PI * x[0]).sin() * sy * sy,
    ]
}

fn lap_w(x: [f64; 2]) -> [f64; 2] {
    let p3 = 2.0 * PI.powi(3);
    [
        p3 * (2.0 * PI * x[1]).sin() * (2.0 * (2.0 * PI * x[0]).cos() - 1.0),
        -p3 * (2.0 * PI * x[0]).sin() * (2.0 * (2.0 * PI * x[1]).cos() - 1.0),
    ]
}

/// Which manufactured problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MmsCase {
    Stokes,
    /// Static elasticity with the given λ/G.
    Elasticity {
        lambda_pa: f64,
    },
}

/// Errors on one mesh: `(h, ‖v − v_h‖_L2, ‖p − p_h‖_L2 (mean-free))`.
pub fn errors(case: MmsCase, n: usize) -> Result<(f64, f64, f64), FsiError> {
    let (kind, material) = match case {
        MmsCase::Stokes => (
            RegionKind::Fluid,
            Material::Fluid {
                density_kg_m3: 1.0,
                viscosity_pa_s: 1.0,
            },
        ),
        MmsCase::Elasticity { lambda_pa } => {
            // G = 1: E = 2(1+ν), ν = λ / (2(λ + G))
            let nu = lambda_pa / (2.0 * (lambda_pa + 1.0));
            (
                RegionKind::Solid,
                Material::Solid {
                    young_pa: 2.0 * (1.0 + nu),
                    poisson: nu,
                    density_kg_m3: 1.0,
                },
            )
        }
    };
    let mesh = test_meshes::rectangle(
        n,
        n,
        1.0,
        1.0,
        vec![test_meshes::region("square", kind)],
        |_| 0,
    );
    let params = FsiParams {
        regions: vec![RegionParams {
            region: "square".into(),
            material,
        }],
        rotation: RotationProfile::None,
        time: TimeParams {
            dt_s: 1e8,
            end_s: 1e8,
            output_interval_s: 1e8,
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
    let load: crate::fsi::solver::ExtraLoad = match case {
        MmsCase::Stokes => Box::new(|_, x, _| {
            let l = lap_w(x);
            let gp = [
                -PI * (PI * x[0]).sin() * (PI * x[1]).cos(),
                -PI * (PI * x[0]).cos() * (PI * x[1]).sin(),
            ];
            [-l[0] + gp[0], -l[1] + gp[1]]
        }),
        MmsCase::Elasticity { lambda_pa } => Box::new(move |_, x, _| {
            let l = lap_w(x);
            let (sx, sy, cx, cy) = (
                (PI * x[0]).sin(),
                (PI * x[1]).sin(),
                (PI * x[0]).cos(),
                (PI * x[1]).cos(),
            );
            let p2 = PI * PI;
            [
                -l[0] + 3.0 * p2 / lambda_pa * sx * sy + p2 * sx * sy,
                -l[1] - p2 / lambda_pa * cx * cy - p2 * cx * cy,
            ]
        }),
    };
    s.set_extra_load(load);
    s.step()?;
    type Exact = Box<dyn Fn([f64; 2]) -> [f64; 2]>;
    let (field, exact_v): (&[f64], Exact) = match case {
        MmsCase::Stokes => (&s.state.v, Box::new(w)),
        MmsCase::Elasticity { lambda_pa } => (
            &s.state.u,
            Box::new(move |x| {
                let g = (PI * x[0]).sin() * (PI * x[1]).sin() / lambda_pa;
                let ww = w(x);
                [ww[0] + g, ww[1]]
            }),
        ),
    };
    let exact_p = |x: [f64; 2]| match case {
        MmsCase::Stokes => (PI * x[0]).cos() * (PI * x[1]).cos(),
        MmsCase::Elasticity { .. } => -PI * (PI * x[0]).cos() * (PI * x[1]).sin(),
    };
    let ops = &s.ops;
    let n_v = ops.n_v;
    // mean of p_h − p over the square (the pinned Stokes pressure has an arbitrary constant)
    let (mut mean, mut area) = (0.0, 0.0);
    let mut ev = 0.0;
    let mut pts = Vec::new();
    for t in 0..mesh.triangles.len() {
        let qps = ops.qps(t)?;
        let d = ops.vspace.elem_dofs[t];
        let pd = ops.pspace.elem_dofs[t].expect("pressure");
        for q in &qps {
            let mut vh = [0.0; 2];
            for a in 0..6 {
                vh[0] += q.phi2[a] * field[d[a]];
                vh[1] += q.phi2[a] * field[n_v + d[a]];
            }
            let ve = exact_v(q.x);
            ev += q.jxw * ((vh[0] - ve[0]).powi(2) + (vh[1] - ve[1]).powi(2));
            let ph: f64 = (0..3).map(|k| q.phi1[k] * s.state.p[pd[k]]).sum();
            let dp = ph - exact_p(q.x);
            mean += q.jxw * dp;
            area += q.jxw;
            pts.push((q.jxw, dp));
        }
    }
    let _ = p2_values;
    let mean = mean / area;
    let ep: f64 = pts.iter().map(|(w, dp)| w * (dp - mean).powi(2)).sum();
    Ok((1.0 / n as f64, ev.sqrt(), ep.sqrt()))
}

/// Observed orders `log(e₁/e₂)/log(h₁/h₂)` between successive meshes.
pub fn orders(e: &[(f64, f64)]) -> Vec<f64> {
    e.windows(2)
        .map(|w| (w[0].1 / w[1].1).ln() / (w[0].0 / w[1].0).ln())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(case: MmsCase) {
        let runs: Vec<(f64, f64, f64)> = [8, 16, 32]
            .iter()
            .map(|&n| errors(case, n).unwrap())
            .collect();
        let ov = orders(&runs.iter().map(|r| (r.0, r.1)).collect::<Vec<_>>());
        let op = orders(&runs.iter().map(|r| (r.0, r.2)).collect::<Vec<_>>());
        eprintln!("{case:?}: {runs:?}\n  velocity orders {ov:?}, pressure orders {op:?}");
        let (v_last, p_last) = (ov[ov.len() - 1], op[op.len() - 1]);
        assert!((v_last - 3.0).abs() < 0.2, "velocity order {v_last}");
        assert!(
            (p_last - 2.0).abs() < 0.2 || p_last > 2.0,
            "pressure order {p_last}"
        );
    }

    #[test]
    fn stokes_taylor_hood_orders() {
        check(MmsCase::Stokes);
    }

    #[test]
    fn near_incompressible_elasticity_does_not_lock() {
        check(MmsCase::Elasticity { lambda_pa: 1e4 });
    }
}
