//! Turek & Hron (2006), "Proposal for numerical benchmarking of
//! fluid–structure interaction between an elastic object and laminar
//! incompressible flow": channel 2.5 × 0.41 m, cylinder r = 0.05 m at
//! (0.2, 0.2), flag 0.35 × 0.02 m; ρ_f = 1000 kg/m³, ν_f = 10⁻³ m²/s;
//! parabolic inflow of mean Ū.
//!
//! | case | Ū (m/s) | drag (N/m) | lift (N/m) | tip u_y (mm) |
//! |------|---------|------------|------------|--------------|
//! | CFD1 | 0.2     | 14.29      | 1.119      | (rigid flag) |
//! | CFD2 | 1.0     | 136.7      | 10.53      | (rigid flag) |
//! | FSI1 | 0.2     | 14.295     | 0.7638     | 0.8209       |
//!
//! FSI1 flag: ρ_s = 1000 kg/m³, ν_s = 0.4, μ_s = 0.5·10⁶ Pa (E = 1.4·10⁶ Pa).
//! Forces act on cylinder + flag.

use super::channel_mesh::{CENTRE_M, ChannelResolution, RADIUS_M, channel_mesh};
use crate::fem::P2Space;
use crate::fsi::error::FsiError;
use crate::fsi::operators::Operators;
use crate::fsi::params::{
    BoundaryCondition, FsiParams, Material, Probe, RegionParams, TimeParams, VelocityProfile,
};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::steady::{solve_steady, steady_force};
use crate::mesh::TriMesh;

/// Reference values.
pub const CFD1_DRAG: f64 = 14.29;
pub const CFD1_LIFT: f64 = 1.119;
pub const CFD2_DRAG: f64 = 136.7;
pub const CFD2_LIFT: f64 = 10.53;
pub const FSI1_TIP_UY_M: f64 = 0.8209e-3;
pub const FSI1_TIP_UX_M: f64 = 0.0227e-3;
pub const FSI1_DRAG: f64 = 14.295;
pub const FSI1_LIFT: f64 = 0.7638;

/// Parameters of a channel case with mean inflow `mean_m_s`.
pub fn channel_params(mean_m_s: f64, with_bar: bool) -> FsiParams {
    let mut regions = vec![RegionParams {
        region: "fluid".into(),
        material: Material::Fluid {
            density_kg_m3: 1000.0,
            viscosity_pa_s: 1.0,
        },
    }];
    if with_bar {
        regions.push(RegionParams {
            region: "bar".into(),
            material: Material::Solid {
                young_pa: 1.4e6,
                poisson: 0.4,
                density_kg_m3: 1000.0,
            },
        });
    }
    let mut bcs = vec![
        BoundaryCondition::Velocity {
            boundary: "inlet".into(),
            profile: VelocityProfile::Parabolic {
                mean_m_s,
                direction: [1.0, 0.0],
            },
            ramp_s: 2.0,
        },
        BoundaryCondition::NoSlip {
            boundary: "walls".into(),
        },
        BoundaryCondition::NoSlip {
            boundary: "cylinder".into(),
        },
        BoundaryCondition::TractionFree {
            boundary: "outlet".into(),
        },
    ];
    if !with_bar {
        bcs.push(BoundaryCondition::NoSlip {
            boundary: "bar".into(),
        });
    }
    FsiParams {
        regions,
        rotation: RotationProfile::None,
        iop_pa: 0.0,
        convection: true,
        boundary_conditions: bcs,
        force_boundaries: vec!["cylinder".into(), "bar".into()],
        probes: vec![Probe {
            name: "A".into(),
            position_m: [0.6, 0.2],
        }],
        time: TimeParams {
            dt_s: 0.005,
            end_s: 20.0,
            output_interval_s: 0.1,
            theta: 0.5,
        },
        energy_growth_limit: 1e12,
        ..Default::default()
    }
}

/// P2 space with the cylinder midpoints on the circle.
pub fn curved_space(mesh: &TriMesh) -> P2Space {
    let mut s = P2Space::new(mesh);
    if let Some(b) = mesh.boundary_index("cylinder") {
        s.snap_boundary_to_circle(mesh, b, CENTRE_M, RADIUS_M);
    }
    s
}

/// Steady CFD case: returns `(drag, lift, unknowns)`.
pub fn steady_cfd(mean_m_s: f64, level: u32) -> Result<(f64, f64, usize), FsiError> {
    steady_cfd_with(mean_m_s, ChannelResolution::level(level))
}

/// [`steady_cfd`] at an explicit resolution.
pub fn steady_cfd_with(
    mean_m_s: f64,
    res: ChannelResolution,
) -> Result<(f64, f64, usize), FsiError> {
    let mesh = channel_mesh(res, false).map_err(FsiError::BadMesh)?;
    let params = channel_params(mean_m_s, false);
    params.validate_for_mesh(&mesh)?;
    let ops = Operators::assemble(&mesh, &params, curved_space(&mesh))?;
    let flow = solve_steady(&ops, true, 30, 1e-10)?;
    let f = steady_force(&ops, &mesh, &flow, &["cylinder", "bar"], true)?;
    Ok((f[0], f[1], ops.n()))
}

/// Outcome of the transient FSI1 run at its end.
#[derive(Clone, Copy, Debug)]
pub struct Fsi1Result {
    pub tip_ux_m: f64,
    pub tip_uy_m: f64,
    pub drag_n_per_m: f64,
    pub lift_n_per_m: f64,
    pub unknowns: usize,
    pub steps: usize,
}

/// Parameters of FSI1: the channel with the elastic flag, output every
/// 0.5 s, the tip probe A = (0.6, 0.2) nudged into the flag.
pub fn fsi1_params(dt_s: f64, end_s: f64, theta: f64) -> FsiParams {
    let mut params = channel_params(0.2, true);
    params.time = TimeParams {
        dt_s,
        end_s,
        output_interval_s: 0.5,
        theta,
    };
    params.probes = vec![Probe {
        name: "A".into(),
        position_m: [0.6 - 1e-7, 0.2],
    }];
    params
}

/// FSI1 with the monolithic transient solver, run until `end_s` (steady state).
pub fn fsi1(
    res: ChannelResolution,
    dt_s: f64,
    end_s: f64,
    theta: f64,
) -> Result<Fsi1Result, FsiError> {
    let mesh = channel_mesh(res, true).map_err(FsiError::BadMesh)?;
    let params = fsi1_params(dt_s, end_s, theta);
    let space = curved_space(&mesh);
    let mut s = crate::fsi::FsiSolver::with_space(&mesh, params, space)?;
    let out = s.run(&crate::fsi::NoControl, &mut |_| {})?;
    let a = out.probes[0].samples.last().copied().unwrap_or_default();
    let f = out.forces.iter().fold([0.0, 0.0], |acc, h| {
        let l = h.samples.last().copied().unwrap_or_default();
        [acc[0] + l.drag_n_per_m, acc[1] + l.lift_n_per_m]
    });
    Ok(Fsi1Result {
        tip_ux_m: a.u_m[0],
        tip_uy_m: a.u_m[1],
        drag_n_per_m: f[0],
        lift_n_per_m: f[1],
        unknowns: out.stats.n_unknowns,
        steps: out.stats.steps,
    })
}

/// Outcome of the steady FSI1 solve.
#[derive(Clone, Debug)]
pub struct Fsi1SteadyResult {
    pub tip_ux_m: f64,
    pub tip_uy_m: f64,
    pub drag_n_per_m: f64,
    pub lift_n_per_m: f64,
    pub unknowns: usize,
    pub iterations: usize,
    pub newton_iterations: usize,
}

/// FSI1 as a steady problem: mesh-update fixed point of
/// [`crate::fsi::steady_fsi`] (fluid on the deformed channel).
pub fn fsi1_steady(res: ChannelResolution) -> Result<Fsi1SteadyResult, FsiError> {
    use crate::fsi::locate::{interpolate, locate};
    use crate::fsi::steady_fsi::{SteadyFsiControls, solve_steady_fsi};
    let mesh = channel_mesh(res, true).map_err(FsiError::BadMesh)?;
    // the time stepping of the transient FSI1 is valid and ignored here
    let params = fsi1_params(0.005, 12.0, 0.6);
    params.validate_for_mesh(&mesh)?;
    let space = curved_space(&mesh);
    let sol = solve_steady_fsi(
        &mesh,
        &params,
        &space,
        SteadyFsiControls::default(),
        &crate::fsi::NoControl,
    )?;
    let (t, r) = locate(&mesh, params.probes[0].position_m)
        .ok_or_else(|| FsiError::BadMesh("tip probe outside the mesh".into()))?;
    let tip = interpolate(&space, &sol.displacement_m, t, r);
    let f = steady_force(&sol.fluid_ops, &mesh, &sol.flow, &["cylinder", "bar"], true)?;
    Ok(Fsi1SteadyResult {
        tip_ux_m: tip[0],
        tip_uy_m: tip[1],
        drag_n_per_m: f[0],
        lift_n_per_m: f[1],
        unknowns: sol.fluid_ops.n(),
        iterations: sol.iterations,
        newton_iterations: sol.newton_iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Issue 3: FSI1 — drag 14.295 and tip u_x 0.0227 mm within 5 %.
    ///
    /// Measured (res `cfd`, Δt 5 ms, θ 0.6, 12 s): drag 14.283, lift 1.1187,
    /// tip u_x 0.02374 mm, tip u_y 1.579 mm. The reference u_y 0.8209 mm is
    /// NOT met (+92 %): on a fixed mesh with linear kinematics the fluid sees
    /// the undeformed flag, so the lift stays at its CFD1 value (1.119 instead
    /// of 0.7638) and the flag bends under the full rigid-flag lift; in the
    /// reference the bent flag sheds part of its lift. The steady solver
    /// [`fsi1_steady`] (mesh update) closes this; see `turek_hron_fsi1_steady`.
    #[test]
    #[ignore = "slow (~18 min debug on the shared 2-core box); CI: cargo test --release -- --ignored"]
    fn turek_hron_fsi1() {
        let r = fsi1(ChannelResolution::cfd(), 0.005, 12.0, 0.6).unwrap();
        eprintln!("FSI1: {r:?}");
        assert!(
            rel(r.drag_n_per_m, FSI1_DRAG) < 0.05,
            "drag {}",
            r.drag_n_per_m
        );
        assert!(
            rel(r.tip_ux_m, FSI1_TIP_UX_M) < 0.05,
            "tip u_x {}",
            r.tip_ux_m
        );
        // the fixed-mesh formulation over-predicts u_y (see above); it must at
        // least have the right sign and order of magnitude
        assert!(
            r.tip_uy_m > 0.5 * FSI1_TIP_UY_M && r.tip_uy_m < 2.5 * FSI1_TIP_UY_M,
            "tip u_y {}",
            r.tip_uy_m
        );
    }

    /// Issue 3: FSI1 tip u_y 0.8209 mm and drag 14.295 within 5 %, by the
    /// steady mesh-update fixed point (the fluid sees the deformed flag).
    ///
    /// Measured (res `cfd`, 54 826 unknowns, 8 fixed-point iterations, 23
    /// Newton steps, 28 s CPU in release): drag 14.2975 (+0.02 %), lift
    /// 0.7596 (−0.56 %), tip u_y 0.8327 mm (+1.44 %), tip u_x 0.02375 mm
    /// (+4.6 %; linear kinematics omits the shortening of the bent flag,
    /// ≈ 0.57 u_y²/L ≈ 0.0011 mm for a uniformly loaded cantilever, so u_x
    /// sits near the 5 % bound; without it 0.0226 mm, −0.4 %).
    #[test]
    #[ignore = "slow (steady NS on 56k unknowns per iteration); CI: cargo test --release -- --ignored"]
    fn turek_hron_fsi1_steady() {
        let r = fsi1_steady(ChannelResolution::cfd()).unwrap();
        eprintln!("FSI1 steady: {r:?}");
        assert_within(&[
            ("tip u_y", r.tip_uy_m, FSI1_TIP_UY_M, 0.05),
            ("drag", r.drag_n_per_m, FSI1_DRAG, 0.05),
            ("tip u_x", r.tip_ux_m, FSI1_TIP_UX_M, 0.05),
            ("lift", r.lift_n_per_m, FSI1_LIFT, 0.05),
        ]);
    }

    /// The coarse steady FSI1 (level 0, 12 619 unknowns) converges and
    /// lands near the reference: measured 8 iterations, tip u_y 0.7814 mm
    /// (−4.8 %), drag 14.324 (+0.2 %), lift 0.7543 (−1.2 %); ~9 s CPU.
    #[test]
    fn fsi1_steady_coarse_converges() {
        let r = fsi1_steady(ChannelResolution::level(0)).unwrap();
        eprintln!("FSI1 steady coarse: {r:?}");
        assert!(r.iterations < 15, "{} iterations", r.iterations);
        assert_within(&[
            ("tip u_y", r.tip_uy_m, FSI1_TIP_UY_M, 0.1),
            ("drag", r.drag_n_per_m, FSI1_DRAG, 0.01),
            ("lift", r.lift_n_per_m, FSI1_LIFT, 0.05),
        ]);
    }

    /// Asserts every `(name, computed, reference, relative tolerance)`.
    fn assert_within(checks: &[(&str, f64, f64, f64)]) {
        for &(name, got, want, tol) in checks {
            assert!(
                rel(got, want) < tol,
                "{name} {got} vs {want} (tolerance {tol})"
            );
        }
    }

    #[test]
    #[ignore = "exploration of mesh resolution (prints only)"]
    fn cfd_resolution_study() {
        for (hb, hw, a) in [
            (0.0015, 0.03, 8e-4),
            (0.0015, 0.015, 2e-4),
            (0.00075, 0.03, 8e-4),
        ] {
            let r = ChannelResolution {
                h_body_m: hb,
                h_wall_m: hw,
                max_area_m2: a,
            };
            let (d, l, n) = steady_cfd_with(0.2, r).unwrap();
            eprintln!("CFD1 hb {hb} hw {hw} a {a}: drag {d:.4} lift {l:.4} ({n} unknowns)");
        }
    }

    /// Issue 3: CFD1 drag 14.29 and lift 1.119 within 1 %.
    #[test]
    #[ignore = "slow (~20 s debug, ~10 s release); CI: cargo test --release -- --ignored"]
    fn turek_hron_cfd1() {
        let (d, l, n) = steady_cfd_with(0.2, ChannelResolution::cfd()).unwrap();
        eprintln!("CFD1: drag {d:.4} lift {l:.4} ({n} unknowns)");
        assert!(rel(d, CFD1_DRAG) < 0.01, "drag {d}");
        assert!(rel(l, CFD1_LIFT) < 0.01, "lift {l}");
    }

    /// Issue 3: CFD2 drag 136.7 and lift 10.53 within 2 %.
    #[test]
    #[ignore = "slow (~25 s debug); CI: cargo test --release -- --ignored"]
    fn turek_hron_cfd2() {
        let (d, l, n) = steady_cfd_with(1.0, ChannelResolution::cfd()).unwrap();
        eprintln!("CFD2: drag {d:.4} lift {l:.4} ({n} unknowns)");
        assert!(rel(d, CFD2_DRAG) < 0.02, "drag {d}");
        assert!(rel(l, CFD2_LIFT) < 0.02, "lift {l}");
    }
}
