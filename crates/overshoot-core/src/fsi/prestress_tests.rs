//! Verification of the initial-stress stiffness of pre-stressed regions
//! (`FsiParams::prestress`): a taut strip's transverse vibration against
//! the string and tensioned-beam formulas.

use crate::fem::test_meshes::{rectangle, region};
use crate::fsi::params::{
    BoundaryCondition, FsiParams, Material, Probe, RegionParams, RegionPrestress, TimeParams,
};
use crate::fsi::{FsiSolver, RotationProfile};
use crate::mesh::RegionKind;

const LENGTH_M: f64 = 10e-3;
const THICKNESS_M: f64 = 0.2e-3;
const DENSITY_KG_M3: f64 = 1000.0;
const YOUNG_PA: f64 = 1e4;
const POISSON: f64 = 0.3;

fn strip_mesh(nx: usize, ny: usize) -> crate::mesh::TriMesh {
    let regions = vec![region("strip", RegionKind::Solid)];
    rectangle(nx, ny, LENGTH_M, THICKNESS_M, regions, |_| 0)
}

fn strip_material() -> RegionParams {
    RegionParams {
        region: "strip".into(),
        material: Material::Solid {
            young_pa: YOUNG_PA,
            poisson: POISSON,
            density_kg_m3: DENSITY_KG_M3,
        },
    }
}

/// Period of the first transverse mode of the strip clamped at both ends,
/// from the up-crossings of its mid-point displacement.
fn first_mode_period_s(tension_pa: f64, expected_period_s: f64) -> f64 {
    let mesh = strip_mesh(40, 2);
    let dt = expected_period_s / 200.0;
    let params = FsiParams {
        regions: vec![strip_material()],
        rotation: RotationProfile::None,
        time: TimeParams {
            dt_s: dt,
            end_s: 2.6 * expected_period_s,
            output_interval_s: dt,
            theta: 0.5,
        },
        iop_pa: 0.0,
        boundary_conditions: ["left", "right"]
            .map(|b| BoundaryCondition::NoSlip { boundary: b.into() })
            .to_vec(),
        probes: vec![Probe {
            name: "mid".into(),
            position_m: [0.5 * LENGTH_M, 0.5 * THICKNESS_M],
        }],
        prestress: vec![RegionPrestress {
            region: "strip".into(),
            stress_pa: tension_pa,
        }],
        // the initial velocity is set after construction, which the
        // divergence guard (energy against the work put in) does not see
        energy_growth_limit: 1e300,
        ..Default::default()
    };
    let mut s = FsiSolver::new(&mesh, params).unwrap();
    // start in the first mode's shape: v_y = V sin(πx/L), u = 0
    let n_v = s.ops.n_v;
    for (d, x) in s.ops.vspace.dof_coords.clone().iter().enumerate() {
        s.state.v[n_v + d] = 1e-4 * (std::f64::consts::PI * x[0] / LENGTH_M).sin();
    }
    s.state.v_prev = s.state.v.clone();
    let steps = (2.6 * expected_period_s / dt).round() as usize;
    for _ in 0..steps {
        s.step().unwrap();
        s.record();
    }
    let samples = &s.output.probes[0].samples;
    // up-crossings of u_y (starts at 0 going up; the next ones are periods)
    let mut crossings = Vec::new();
    for w in samples.windows(2) {
        let (a, b) = (w[0].u_m[1], w[1].u_m[1]);
        if a < 0.0 && b >= 0.0 {
            crossings.push(w[0].t_s + (w[1].t_s - w[0].t_s) * (-a) / (b - a));
        }
    }
    assert!(crossings.len() >= 2, "{} up-crossings", crossings.len());
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// A taut strip rings at the frequency of a stiff string clamped at both
/// ends (Fletcher 1964, JASA 36:203): `f₁ = f_s √(1+B) (1 + 2√B/π + 4B/π²)`,
/// `f_s = (1/2L)√(s/ρ)`, `B = π² E′I / (T L²) = π² E′ t² / (12 s L²)`
/// (plane strain `E′ = E/(1−ν²)`); here B = 0.0036, so bending adds 4 %.
#[test]
fn a_taut_strip_rings_at_the_string_frequency() {
    let tension_pa = 1000.0;
    let f_string = (tension_pa / DENSITY_KG_M3).sqrt() / (2.0 * LENGTH_M);
    let e_plane = YOUNG_PA / (1.0 - POISSON * POISSON);
    let bending_term = e_plane * THICKNESS_M.powi(2) / (12.0 * DENSITY_KG_M3);
    let pi = std::f64::consts::PI;
    let b = pi * pi * e_plane * THICKNESS_M.powi(2) / (12.0 * tension_pa * LENGTH_M.powi(2));
    let f_expected =
        f_string * (1.0 + b).sqrt() * (1.0 + 2.0 * b.sqrt() / pi + 4.0 * b / (pi * pi));
    // clamped–clamped beam without tension: β₁L = 4.730
    let f_bending = 4.730f64.powi(2) / (2.0 * pi * LENGTH_M.powi(2)) * bending_term.sqrt();
    let f = 1.0 / first_mode_period_s(tension_pa, 1.0 / f_expected);
    let rel = (f - f_expected) / f_expected;
    assert!(
        rel.abs() < 0.01,
        "f {f:.3} Hz vs {f_expected:.3} Hz (string {f_string:.3}, B {b:.2e}): {:+.2} %",
        100.0 * rel
    );
    // without the tension only bending is left: ten times slower here
    let f_slack = 1.0 / first_mode_period_s(0.0, 1.0 / f_bending);
    assert!(
        ((f_slack - f_bending) / f_bending).abs() < 0.05,
        "untensioned strip {f_slack:.3} Hz vs clamped beam {f_bending:.3} Hz"
    );
}

#[test]
fn prestress_must_be_a_tension_in_a_solid_region() {
    let mesh = strip_mesh(4, 1);
    let base = FsiParams {
        regions: vec![strip_material()],
        rotation: RotationProfile::None,
        ..Default::default()
    };
    for (name, stress) in [("strip", -5.0), ("nowhere", 5.0)] {
        let mut p = base.clone();
        p.prestress = vec![RegionPrestress {
            region: name.into(),
            stress_pa: stress,
        }];
        let e = FsiSolver::new(&mesh, p).err().expect("refused").to_string();
        assert!(e.contains("prestress"), "{e}");
    }
}
