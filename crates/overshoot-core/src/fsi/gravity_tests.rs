//! Gravity (`FsiParams::gravity`): a fluid at rest in a closed box carries
//! the hydrostatic pressure; the lab vector is read in the rotating frame.

use crate::fem::test_meshes;
use crate::fsi::params::{
    BoundaryCondition, FsiParams, Gravity, Material, RegionParams, TimeParams,
};
use crate::fsi::{FsiSolver, NoControl, RotationProfile};
use crate::mesh::RegionKind;

/// Water in a 10 × 10 mm closed box under `g`, a few steps from rest: the
/// velocity stays at round-off (P1 pressure represents the linear
/// hydrostatic field exactly) and the pressure drop across the box is
/// `ρ |g| H` along `g` (pressure pinned at one vertex, so differences).
fn hydrostatic_box(g_lab: [f64; 2]) -> (f64, [f64; 2]) {
    let h = 0.01;
    let mesh = test_meshes::rectangle(
        8,
        8,
        h,
        h,
        vec![test_meshes::region("water", RegionKind::Fluid)],
        |_| 0,
    );
    let params = FsiParams {
        regions: vec![RegionParams {
            region: "water".into(),
            material: Material::Fluid {
                density_kg_m3: 1000.0,
                viscosity_pa_s: 1e-3,
            },
        }],
        rotation: RotationProfile::None,
        time: TimeParams {
            dt_s: 1e-3,
            end_s: 5e-3,
            output_interval_s: 5e-3,
            theta: 0.5,
        },
        boundary_conditions: ["bottom", "right", "top", "left"]
            .iter()
            .map(|b| BoundaryCondition::NoSlip {
                boundary: b.to_string(),
            })
            .collect(),
        iop_pa: 0.0,
        gravity: Some(Gravity {
            accel_m_s2: g_lab,
            ramp_s: 0.0,
        }),
        ..Default::default()
    };
    let mut solver = FsiSolver::new(&mesh, params).unwrap();
    solver.run(&NoControl, &mut |_| {}).unwrap();
    let f = solver.frame();
    let speed = f
        .velocity_m_s
        .iter()
        .fold(0.0f64, |m, v| m.max(v[0].hypot(v[1])));
    // pressure gradient from the corners: p(x) = p0 + ∇p · x
    let at = |x: f64, y: f64| {
        let k = mesh
            .nodes
            .iter()
            .position(|n| (n.x - x).abs() < 1e-12 && (n.y - y).abs() < 1e-12)
            .unwrap();
        f.pressure_pa[k]
    };
    let grad = [
        (at(h, 0.0) - at(0.0, 0.0)) / h,
        (at(0.0, h) - at(0.0, 0.0)) / h,
    ];
    (speed, grad)
}

#[test]
fn gravity_gives_the_hydrostatic_pressure() {
    let (speed, grad) = hydrostatic_box([0.0, -9.81]);
    // against the free-fall speed g·t = 0.05 m/s it would reach unsupported
    assert!(
        speed < 1e-7 * 9.81 * 5e-3,
        "fluid should stay at rest: {speed:e} m/s"
    );
    // ∇p = ρ g
    assert!((grad[1] + 9810.0).abs() < 1e-6 * 9810.0, "{grad:?}");
    assert!(grad[0].abs() < 1e-6 * 9810.0, "{grad:?}");
}

/// Lab gravity `(0, −g)` read in a frame turned by +90° is `(−g, 0)`; the
/// ramp is half-way at half its time and full after it.
#[test]
fn gravity_is_fixed_in_the_lab_frame() {
    let g = Gravity {
        accel_m_s2: [0.0, -9.81],
        ramp_s: 2.0,
    };
    let turned = g.in_frame(std::f64::consts::FRAC_PI_2, 3.0);
    assert!(
        (turned[0] + 9.81).abs() < 1e-12 && turned[1].abs() < 1e-12,
        "{turned:?}"
    );
    let half = g.in_frame(0.0, 1.0);
    assert!((half[1] + 0.5 * 9.81).abs() < 1e-12, "{half:?}");
    assert_eq!(g.in_frame(0.0, 0.0), [0.0, 0.0]);
}
