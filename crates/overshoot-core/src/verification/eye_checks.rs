//! A toy eye for rigid-body and budget checks: a disc (R = 12 mm) whose
//! outer band r > 10.8 mm is the rigid `sclera`, a solid `lens`
//! (circle of radius 3 mm centred 5 mm off-axis, E 1.5 MPa, ν 0.49,
//! ρ 1100) tied to the sclera by a horizontal solid band `zonules`
//! (±0.6 mm, E 950 kPa, ν 0.49) through its centre, and the fluid
//! `vitreous` (ρ 1000, μ 0.74 mPa·s) elsewhere.

use crate::fem::test_meshes::{disc_with_regions, region};
use crate::fsi::params::{
    DampingParams, FsiParams, LensPoseParams, Material, RegionParams, TimeParams,
};
use crate::fsi::rotation::RotationProfile;
use crate::mesh::{RegionKind, TriMesh};

pub const RADIUS_M: f64 = 12e-3;
pub const LENS_CENTRE_M: [f64; 2] = [0.0, 5e-3];
pub const LENS_RADIUS_M: f64 = 3e-3;
/// Half-width of the horizontal solid band that ties the lens to the sclera.
pub const ZONULE_HALF_WIDTH_M: f64 = 0.6e-3;

/// The toy-eye mesh.
pub fn toy_eye_mesh(n_rings: usize) -> TriMesh {
    disc_with_regions(
        RADIUS_M,
        n_rings,
        0.3,
        vec![
            region("vitreous", RegionKind::Fluid),
            region("lens", RegionKind::Solid),
            region("sclera", RegionKind::Rigid),
            region("zonules", RegionKind::Solid),
        ],
        |c| {
            let r = c[0].hypot(c[1]);
            if r > 0.9 * RADIUS_M {
                2
            } else if (c[0] - LENS_CENTRE_M[0]).hypot(c[1] - LENS_CENTRE_M[1]) < LENS_RADIUS_M {
                1
            } else if (c[1] - LENS_CENTRE_M[1]).abs() < ZONULE_HALF_WIDTH_M {
                3
            } else {
                0
            }
        },
    )
}

/// Parameters of the toy eye with the paper's trapezoid shortened to 10°.
pub fn toy_eye_params(
    lens: Material,
    rotation: RotationProfile,
    end_s: f64,
    theta: f64,
) -> FsiParams {
    FsiParams {
        regions: vec![
            RegionParams {
                region: "vitreous".into(),
                material: Material::Fluid {
                    density_kg_m3: 1000.0,
                    viscosity_pa_s: 0.74e-3,
                },
            },
            RegionParams {
                region: "lens".into(),
                material: lens,
            },
            RegionParams {
                region: "sclera".into(),
                material: Material::Rigid,
            },
            RegionParams {
                region: "zonules".into(),
                material: Material::Solid {
                    young_pa: 950e3,
                    poisson: 0.49,
                    density_kg_m3: 1000.0,
                },
            },
        ],
        rotation,
        time: TimeParams {
            dt_s: 2e-4,
            end_s,
            output_interval_s: 4e-4,
            theta,
        },
        lens: Some(LensPoseParams {
            region: "lens".into(),
            pivot_m: [0.0, LENS_CENTRE_M[1] + LENS_RADIUS_M],
            optical_axis: [0.0, 1.0],
        }),
        ..Default::default()
    }
}

/// The paper's lens material.
pub fn lens_material() -> Material {
    Material::Solid {
        young_pa: 1.5e6,
        poisson: 0.49,
        density_kg_m3: 1100.0,
    }
}

/// A short 10° trapezoid (same rates as the paper).
pub fn short_rotation() -> RotationProfile {
    RotationProfile::Trapezoidal {
        angle_deg: 10.0,
        peak_deg_s: 1700.0,
        accel_deg_s2: 60000.0,
        decel_deg_s2: 60000.0,
        start_s: 0.0,
    }
}

/// Damping on the lens (Table 3 control points).
pub fn lens_damping() -> DampingParams {
    DampingParams::paper_table3(vec!["lens".into()])
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;

    use super::*;
    use crate::fsi::{FsiError, FsiSolver, NoControl};

    /// Issue 3: with no rotation nothing moves (|u| < 1e-12 m).
    #[test]
    fn no_rotation_nothing_moves() {
        let mesh = toy_eye_mesh(12);
        let p = toy_eye_params(lens_material(), RotationProfile::None, 0.01, 0.5);
        let mut s = FsiSolver::new(&mesh, p).unwrap();
        s.run(&NoControl, &mut |_| {}).unwrap();
        let umax = s.state.u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(umax < 1e-12, "{umax}");
    }

    /// Issue 3: with the lens glued rigid it follows the globe exactly
    /// (zero motion relative to the eye), while the vitreous does move.
    #[test]
    fn glued_lens_follows_the_globe() {
        let mesh = toy_eye_mesh(12);
        let p = toy_eye_params(Material::Rigid, short_rotation(), 0.02, 0.5);
        let mut s = FsiSolver::new(&mesh, p).unwrap();
        let out = s.run(&NoControl, &mut |_| {}).unwrap();
        assert!(
            out.lens_pose
                .iter()
                .all(|l| l.dec_mm == 0.0 && l.tilt_deg == 0.0)
        );
        let ke = out.energy.iter().map(|e| e.kinetic_j).fold(0.0, f64::max);
        assert!(ke > 1e-9, "vitreous should move relative to the eye: {ke}");
    }

    /// The energy budget closes for θ = ½ (Crank–Nicolson), with a
    /// deformable lens, time-varying Kelvin–Voigt damping and refactorisations.
    #[test]
    fn energy_budget_closes_and_lens_lags() {
        let mesh = toy_eye_mesh(12);
        let mut p = toy_eye_params(lens_material(), short_rotation(), 0.03, 0.5);
        p.damping = Some(lens_damping());
        let mut s = FsiSolver::new(&mesh, p).unwrap();
        let out = s.run(&NoControl, &mut |_| {}).unwrap();
        let closure = out.energy_closure();
        eprintln!(
            "energy closure {closure:.3e}, factorisations {}",
            out.stats.factorisations
        );
        assert!(closure < 1e-8, "{closure}");
        assert!(out.stats.factorisations > 1);
        let dec = out
            .lens_pose
            .iter()
            .map(|l| l.dec_mm.abs())
            .fold(0.0, f64::max);
        assert!(dec > 1e-6, "a denser lens must lag the globe: {dec} mm");
    }

    #[test]
    fn non_finite_load_reports_divergence_with_region() {
        let mesh = toy_eye_mesh(8);
        let p = toy_eye_params(lens_material(), short_rotation(), 0.01, 0.5);
        let mut s = FsiSolver::new(&mesh, p).unwrap();
        s.set_extra_load(Box::new(|t, _, _| {
            if t > 0.001 {
                [f64::NAN, 0.0]
            } else {
                [0.0, 0.0]
            }
        }));
        let e = s.run(&NoControl, &mut |_| {}).unwrap_err();
        assert!(
            matches!(e, FsiError::Diverged { step, .. } if step > 1),
            "{e}"
        );
        assert!(e.to_string().contains("region"), "{e}");
    }

    #[test]
    fn cancel_flag_stops_the_run() {
        let mesh = toy_eye_mesh(8);
        let p = toy_eye_params(lens_material(), short_rotation(), 0.01, 0.5);
        let mut s = FsiSolver::new(&mesh, p).unwrap();
        let flag = AtomicBool::new(true);
        let e = s.run(&flag, &mut |_| {}).unwrap_err();
        assert!(matches!(e, FsiError::Cancelled { step: 1, .. }), "{e}");
    }
}
