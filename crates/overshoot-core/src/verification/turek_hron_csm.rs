//! Turek–Hron CSM1: the elastic flag of the FSI benchmarks alone, clamped
//! to its cylinder and bent by gravity — the published check of a
//! St. Venant–Kirchhoff solid at large deflection (Turek & Hron 2006,
//! table "CSM1": tip point A `u_x = −7.187 mm`, `u_y = −66.10 mm`).
//!
//! Geometry: the bar `[0.2 + √(0.05² − (y − 0.2)²), 0.6] × [0.19, 0.21]` m,
//! its left end on the cylinder arc (centre (0.2, 0.2), radius 0.05)
//! clamped; ρ = 1000 kg/m³, ν = 0.4, μ = 0.5 MPa (E = 1.4 MPa), plane
//! strain; gravity g = 2 m/s² in −y. CSM1 is static; the transient solver
//! reaches it by ramping the gravity on smoothly over [`RAMP_S`] and
//! stepping with backward Euler (θ = 1) at steps of a tenth of the first
//! bending period (≈ 0.9 s), whose numerical damping leaves the flag at
//! rest (checked by the caller through `tip_speed_m_s`). A Kelvin–Voigt
//! damping was tried first and is not used: the solver's damping acts on
//! the linear strain rate `sym ∇v`, which is not zero for a rigid rotation
//! rate about a rotated state (`sym(Ṙ) = −φ̇ sin φ I`), so at the flag's
//! tip rotation it resisted the bending far more than at rest and the flag
//! crept towards its rest state over tens of seconds.
//!
//! Linear elasticity gives almost no axial tip displacement (`u_x` is a
//! large-rotation effect), so `u_x` separates the two kinematics sharply.

use crate::fem::{LinearSolverKind, test_meshes};
use crate::fsi::params::{BoundaryCondition, FsiParams, Material, Probe, RegionParams, TimeParams};
use crate::fsi::{FsiError, FsiSolver, NoControl, RotationProfile};
use crate::mesh::{RegionKind, TriMesh};

/// Published tip displacements of CSM1 (m).
pub const CSM1_TIP_UX_M: f64 = -7.187e-3;
pub const CSM1_TIP_UY_M: f64 = -66.10e-3;

/// Gravity is ramped on as `(1 − cos(π t / RAMP_S)) / 2` (s).
pub const RAMP_S: f64 = 2.0;

/// Outcome of one CSM1 run.
#[derive(Clone, Debug)]
pub struct Csm1Result {
    pub tip_ux_m: f64,
    pub tip_uy_m: f64,
    /// |v| at the tip at the end (m/s): how close to static the end is.
    pub tip_speed_m_s: f64,
    pub unknowns: usize,
    pub steps: usize,
    pub newton_corrections: usize,
    pub tangent_factorisations: usize,
}

/// The flag with `nx × ny` cells (ny even puts a vertex at the tip point
/// A = (0.6, 0.2)); boundaries `bottom`, `right`, `top`, `left` (clamped).
pub fn csm_flag_mesh(nx: usize, ny: usize) -> TriMesh {
    let mut mesh = test_meshes::rectangle(
        nx,
        ny,
        1.0,
        1.0,
        vec![test_meshes::region("flag", RegionKind::Solid)],
        |_| 0,
    );
    for p in &mut mesh.nodes {
        let y = 0.19 + 0.02 * p.y;
        let x_left = 0.2 + (0.05f64.powi(2) - (y - 0.2).powi(2)).sqrt();
        p.x = x_left + p.x * (0.6 - x_left);
        p.y = y;
    }
    mesh
}

/// The CSM1 parameters on [`csm_flag_mesh`]: step `dt_s`, end `end_s`.
pub fn csm1_params(dt_s: f64, end_s: f64, geometric_nonlinearity: bool) -> FsiParams {
    FsiParams {
        regions: vec![RegionParams {
            region: "flag".into(),
            material: Material::Solid {
                young_pa: 1.4e6,
                poisson: 0.4,
                density_kg_m3: 1000.0,
            },
        }],
        rotation: RotationProfile::None,
        damping: None,
        time: TimeParams {
            dt_s,
            end_s,
            output_interval_s: end_s,
            theta: 1.0,
        },
        geometric_nonlinearity,
        // quasi-static steps: M/Δt no longer dominates the velocity block,
        // which the geometric stiffness of the bending stress makes
        // indefinite; the signed-pivot LDLᵀ needs a positive one
        linear_solver: LinearSolverKind::Lu,
        boundary_conditions: vec![BoundaryCondition::NoSlip {
            boundary: "left".into(),
        }],
        probes: vec![Probe {
            name: "A".into(),
            position_m: [0.6 - 1e-9, 0.2],
        }],
        ..Default::default()
    }
}

/// Runs CSM1 on an `nx × ny` flag to `end_s` with steps of `dt_s`.
pub fn csm1(
    nx: usize,
    ny: usize,
    dt_s: f64,
    end_s: f64,
    geometric_nonlinearity: bool,
) -> Result<Csm1Result, FsiError> {
    csm1_with(nx, ny, csm1_params(dt_s, end_s, geometric_nonlinearity))
}

/// As [`csm1`] with the parameters given (e.g. another linear solver).
pub fn csm1_with(nx: usize, ny: usize, params: FsiParams) -> Result<Csm1Result, FsiError> {
    let mesh = csm_flag_mesh(nx, ny);
    let mut solver = FsiSolver::new(&mesh, params)?;
    let (rho, g) = (1000.0, 2.0);
    solver.set_extra_load(Box::new(move |t, _, _| {
        let ramp = if t < RAMP_S {
            0.5 * (1.0 - (std::f64::consts::PI * t / RAMP_S).cos())
        } else {
            1.0
        };
        [0.0, -rho * g * ramp]
    }));
    let out = solver.run(&NoControl, &mut |_| {})?;
    let a = out.probes[0].samples.last().copied().unwrap_or_default();
    Ok(Csm1Result {
        tip_ux_m: a.u_m[0],
        tip_uy_m: a.u_m[1],
        tip_speed_m_s: a.v_m_s[0].hypot(a.v_m_s[1]),
        unknowns: out.stats.n_unknowns,
        steps: out.stats.steps,
        newton_corrections: out.stats.newton_corrections,
        tangent_factorisations: out.stats.tangent_factorisations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// St. Venant–Kirchhoff reproduces CSM1 (both tip components within
    /// 1 % on 40 × 4 cells, closer on 80 × 8); the linear model does not
    /// (no axial tip displacement, `u_y` 2.7 % too large).
    #[test]
    fn turek_hron_csm1() {
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        let mut errors = Vec::new();
        for (nx, ny) in [(40, 4), (80, 8)] {
            let svk = csm1(nx, ny, 0.1, 12.0, true).unwrap();
            eprintln!("CSM1 SVK {nx}×{ny}: {svk:?}");
            assert!(svk.tip_speed_m_s < 1e-8, "not static yet: {svk:?}");
            errors.push([
                rel(svk.tip_ux_m, CSM1_TIP_UX_M),
                rel(svk.tip_uy_m, CSM1_TIP_UY_M),
            ]);
        }
        eprintln!("relative errors (u_x, u_y): {errors:?}");
        assert!(errors[0].iter().all(|&e| e < 0.01), "{errors:?}");
        assert!(errors[1].iter().all(|&e| e < 0.005), "{errors:?}");
        let lin = csm1(40, 4, 0.1, 12.0, false).unwrap();
        eprintln!("CSM1 linear: {lin:?}");
        assert!(lin.tip_ux_m.abs() < 1e-3 * CSM1_TIP_UX_M.abs(), "{lin:?}");
        assert!(rel(lin.tip_uy_m, CSM1_TIP_UY_M) > 0.02, "{lin:?}");
        assert_eq!(lin.newton_corrections, 0);
    }

    /// With the LDLᵀ back end the quasi-static steps fail (the tangent makes
    /// the velocity block indefinite); the error says where and what to use.
    #[test]
    fn quasi_static_svk_on_ldlt_fails_with_advice() {
        let mut params = csm1_params(0.25, 2.0, true);
        params.linear_solver = LinearSolverKind::Ldlt;
        let err = csm1_with(20, 2, params).unwrap_err().to_string();
        eprintln!("{err}");
        assert!(err.contains("diverged at t ="), "{err}");
        assert!(err.contains("linear_solver = \"lu\""), "{err}");
    }

    /// The energy budget closes with St. Venant–Kirchhoff on (the elastic
    /// energy includes `∫ G (E:E − ε:ε)`, the remainder's work is not body
    /// work): the flag swinging under a quickly ramped gravity with
    /// Crank–Nicolson (θ = ½, no numerical dissipation), 0.6 s, tip
    /// deflection 0.11 m. Measured closure 3.7·10⁻⁶ at the Newton tolerance
    /// 10⁻⁷; it is that tolerance's (2·10⁻⁹ at 10⁻¹¹).
    #[test]
    fn svk_energy_budget_closes_on_the_swinging_flag() {
        let mut params = csm1_params(2e-3, 0.6, true);
        params.time.theta = 0.5;
        params.gravity = Some(crate::fsi::params::Gravity {
            accel_m_s2: [0.0, -2.0],
            ramp_s: 0.1,
        });
        let mesh = csm_flag_mesh(20, 2);
        let mut solver = FsiSolver::new(&mesh, params).unwrap();
        let out = solver.run(&NoControl, &mut |_| {}).unwrap();
        let tip = out.probes[0].samples.last().unwrap().u_m;
        let closure = out.energy_closure();
        eprintln!(
            "tip {tip:?}, closure {closure:e}, {:?}",
            out.stats.newton_corrections
        );
        assert!(tip[1] < -0.03, "large deflection expected: {tip:?}");
        assert!(closure < 2e-5, "energy closure {closure:e}");
    }
}
