//! The reduced model against the full solver on the toy eye.

use crate::fsi::benchmarks::eye_checks;
use crate::fsi::history_deviation::{CameraSampling, HistoryDeviation, pose_deviation};
use crate::fsi::params::{DampingParams, FsiParams};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::{FsiError, FsiSolver, NoControl};
use crate::mesh::TriMesh;

use super::{ReducedOptions, ReducedSolver};

/// The toy eye turned by the paper's trapezoid (90°, 1700 °/s), damping
/// C(t) of Table 3 on its zonule band, to 0.15 s.
fn damped_toy_eye() -> (TriMesh, FsiParams) {
    let mesh = eye_checks::toy_eye_mesh(8);
    let mut params = eye_checks::toy_eye_params(
        eye_checks::lens_material(),
        RotationProfile::default(),
        0.15,
        0.5,
    );
    params.damping = Some(DampingParams::paper_table3(vec!["zonules".into()]));
    (mesh, params)
}

fn full_pose(mesh: &TriMesh, params: &FsiParams) -> Vec<crate::fsi::output::LensPose> {
    let mut full = FsiSolver::new(mesh, params.clone()).unwrap();
    full.run(&NoControl, &mut |_| {}).unwrap().lens_pose
}

fn reduced_deviation(
    mesh: &TriMesh,
    params: &FsiParams,
    reference: &[crate::fsi::output::LensPose],
    opts: &ReducedOptions,
) -> (HistoryDeviation, ReducedSolver, crate::fsi::FsiOutput) {
    let mut rom = ReducedSolver::new(mesh, params.clone(), opts).unwrap();
    let out = rom.run(&NoControl, None).unwrap();
    let dev = pose_deviation(&out.lens_pose, reference, CameraSampling::default()).unwrap();
    (dev, rom, out)
}

/// Measured (2026-12-15, defaults: 24 states per sequence, shift 12 Δt,
/// sequences at ω̂ on 3 damping levels, lagged Coriolis coupling):
/// dimension 113, history within 1.5 % (dec), 0.8 % (tilt), 2.1 % (eq. 4)
/// as the camera sees it (with a fixed-point Coriolis solve, twice the
/// solves: 1.0 / 0.7 / 1.2 %); with
/// sequences at both ω = 0 and ω̂ (151 dimensions) 0.27 / 0.02 / 0.48 %;
/// at ω = 0 only 5.0 % / 1.6 % / 10.6 %.
#[test]
fn reduced_run_follows_the_full_run_on_the_damped_toy_eye() {
    let (mesh, params) = damped_toy_eye();
    let reference = full_pose(&mesh, &params);
    let (dev, rom, out) = reduced_deviation(&mesh, &params, &reference, &ReducedOptions::default());
    println!(
        "dimension {}: {dev:?}, closure {:.1e}, fluid divergence {:.1e}",
        rom.dimension(),
        out.energy_closure(),
        rom.fluid_divergence_rel()
    );
    assert!(
        dev.dec_camera < 0.02 && dev.tilt_camera < 0.02 && dev.eq4_camera < 0.025,
        "{dev:?}"
    );
    assert!(out.energy_closure() < 1e-8, "{}", out.energy_closure());
    assert!(
        rom.fluid_divergence_rel() < 1e-6,
        "{}",
        rom.fluid_divergence_rel()
    );
    assert_eq!(out.lens_pose.len(), reference.len());
    let without_coriolis = ReducedOptions {
        coriolis_sequences: false,
        ..Default::default()
    };
    let (dev_nc, _, _) = reduced_deviation(&mesh, &params, &reference, &without_coriolis);
    println!("without the Coriolis sequences: {dev_nc:?}");
    assert!(
        dev_nc.dec_camera > 2.0 * dev.dec_camera,
        "{dev_nc:?} vs {dev:?}"
    );
}

/// With the full run's own velocities in the basis the reduced run
/// reproduces it: what is left is only the projection, so the reduced
/// scheme is the full one.
#[test]
fn reduced_run_with_the_full_trajectory_in_its_basis_reproduces_it() {
    let (mesh, params) = damped_toy_eye();
    let mut full = FsiSolver::new(&mesh, params.clone()).unwrap();
    let mut snapshots = Vec::new();
    let out = full
        .run(&NoControl, &mut |_| {})
        .map(|o| o.lens_pose)
        .unwrap();
    // a second full run, keeping every state
    let mut again = FsiSolver::new(&mesh, params.clone()).unwrap();
    let steps = (params.time.end_s / params.time.dt_s).round() as usize;
    for _ in 0..steps {
        again.step().unwrap();
        snapshots.push(again.state.v.clone());
    }
    let opts = ReducedOptions {
        states_per_sequence: 2,
        coriolis_sequences: false,
        ..Default::default()
    };
    let fresh = FsiSolver::new(&mesh, params).unwrap();
    let mut rom = ReducedSolver::from_full_with(fresh, &opts, snapshots).unwrap();
    let pose = rom.run(&NoControl, None).unwrap().lens_pose;
    let dev = pose_deviation(&pose, &out, CameraSampling::default()).unwrap();
    assert!(dev.dec_raw < 1e-6 && dev.tilt_raw < 1e-6, "{dev:?}");
}

#[test]
fn reduced_model_refuses_what_it_does_not_represent() {
    let (mesh, params) = damped_toy_eye();
    for (what, p) in [
        (
            "convection",
            FsiParams {
                convection: true,
                ..params.clone()
            },
        ),
        (
            "geometric nonlinearity",
            FsiParams {
                geometric_nonlinearity: true,
                ..params.clone()
            },
        ),
    ] {
        match ReducedSolver::new(&mesh, p, &ReducedOptions::default()) {
            Err(FsiError::Reduced(m)) => assert!(m.contains(what), "{m}"),
            other => panic!("{what}: expected a refusal, got {:?}", other.err()),
        }
    }
    let bad = ReducedOptions {
        states_per_sequence: 0,
        ..Default::default()
    };
    assert!(matches!(
        ReducedSolver::new(&mesh, params.clone(), &bad),
        Err(FsiError::Reduced(_))
    ));
    let bad = ReducedOptions {
        shift_steps: f64::NAN,
        ..Default::default()
    };
    assert!(matches!(
        ReducedSolver::new(&mesh, params, &bad),
        Err(FsiError::Reduced(_))
    ));
}

/// A run shorter than the shifted step (12 Δt) still builds: the shift only
/// sets the Krylov sequences, not the run.
#[test]
fn a_run_shorter_than_the_krylov_shift_builds_and_runs() {
    let (mesh, mut params) = damped_toy_eye();
    params.time.end_s = 4.0 * params.time.dt_s;
    let mut rom = ReducedSolver::new(&mesh, params, &ReducedOptions::default()).unwrap();
    let out = rom.run(&NoControl, None).unwrap();
    assert_eq!(out.stats.steps, 4);
}
