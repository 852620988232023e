//! The reduced model against the full solver on the toy eye.

use crate::fsi::params::{DampingParams, FsiParams};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::{FsiError, FsiSolver, NoControl};
use crate::mesh::TriMesh;
use crate::study::history_deviation::{CameraSampling, HistoryDeviation, pose_deviation};
use crate::verification::eye_checks;

use super::error::ReducedError;
use super::{ReducedOptions, ReducedSolver};

/// The toy eye turned by the paper's trapezoid (90°, 1700 °/s), damping
/// C(t) of Table 3 on its zonule band, to 0.15 s.
pub(crate) fn damped_toy_eye() -> (TriMesh, FsiParams) {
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

/// Measured (2026-12-15, defaults: 24 states per sequence, sequences at ω̂
/// on 3 damping levels, lagged Coriolis coupling, shift adapted from 12 Δt
/// to the decay read by the pilot): dimension 91, history within 0.31 %
/// (dec), 0.15 % (tilt), 0.71 % (eq. 4) as the camera sees it (at the fixed
/// 12 Δt: 1.5 / 0.8 / 2.1 %); without the Coriolis coupling 5.9 / 1.0 /
/// 11.5 %.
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
            Err(FsiError::Reduced(ReducedError::OutOfScope { what: m })) => {
                assert!(m.contains(what), "{m}")
            }
            other => panic!("{what}: expected a refusal, got {:?}", other.err()),
        }
    }
    let bad = ReducedOptions {
        states_per_sequence: 0,
        ..Default::default()
    };
    assert!(matches!(
        ReducedSolver::new(&mesh, params.clone(), &bad),
        Err(FsiError::Reduced(ReducedError::BadOptions { .. }))
    ));
    let bad = ReducedOptions {
        shift_steps: vec![12.0, f64::NAN],
        ..Default::default()
    };
    assert!(matches!(
        ReducedSolver::new(&mesh, params, &bad),
        Err(FsiError::Reduced(ReducedError::BadOptions { .. }))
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

/// The ringing estimate of the shift adaptation reads a damped sine's
/// frequency after the stop, an overdamped decay's rate, and nothing from a
/// flat trace.
#[test]
fn ringing_is_read_from_the_crossings_after_the_stop() {
    let pose = |f: fn(f64) -> f64| -> Vec<crate::fsi::output::LensPose> {
        (0..800)
            .map(|k| {
                let t = k as f64 * 4e-4;
                crate::fsi::output::LensPose {
                    t_s: t,
                    dec_mm: f(t),
                    ..Default::default()
                }
            })
            .collect()
    };
    let ringing = pose(|t| {
        if t < 0.08 {
            0.0
        } else {
            0.01 + (-(t - 0.08) / 0.05).exp() * (std::f64::consts::TAU * 23.0 * (t - 0.08)).cos()
        }
    });
    let omega = super::ringing_rad_s(&ringing, 0.08).unwrap();
    let f_hz = omega / std::f64::consts::TAU;
    assert!((f_hz - 23.0).abs() < 0.5, "{f_hz}");
    // no ringing: the decay rate instead (τ = 20 ms after the stop)
    let creeping = pose(|t| {
        if t < 0.08 {
            1.0
        } else {
            (-(t - 0.08) / 0.02).exp()
        }
    });
    let rate = super::ringing_rad_s(&creeping, 0.08).unwrap();
    assert!((rate * 0.02 - 1.0).abs() < 0.05, "{rate}");
    let flat = pose(|_| 0.5);
    assert!(super::ringing_rad_s(&flat, 0.08).is_none());
}

/// Softer zonules ring lower; the shift adaptation rebuilds nearer that
/// frequency and the reduced run still follows the full one.
#[test]
fn the_shift_follows_a_softer_suspension() {
    let (mesh, mut params) = damped_toy_eye();
    params.time.end_s = 0.3;
    for r in &mut params.regions {
        if r.region == "zonules" {
            r.material = crate::fsi::params::Material::Solid {
                young_pa: 30e3,
                poisson: 0.49,
                density_kg_m3: 1000.0,
            };
        }
    }
    let reference = full_pose(&mesh, &params);
    let (adapted, rom, _) =
        reduced_deviation(&mesh, &params, &reference, &ReducedOptions::default());
    let times = rom.build_times();
    let fixed = ReducedOptions {
        adapt_shift: false,
        ..Default::default()
    };
    let (plain, _, _) = reduced_deviation(&mesh, &params, &reference, &fixed);
    println!(
        "adapted {:?} ({:.1} Hz): {adapted:?}\nfixed 12: {plain:?}",
        times.shift_steps, times.pilot_ringing_hz
    );
    // measured: adapted to 245 Δt (decay rate 2.8 Hz, no ringing) 1.3 / 0.6
    // / 2.9 %, fixed at 12 Δt 8.3 / 5.0 / 10.6 % (96 Δt by hand: 0.6 %)
    assert!(times.shift_steps[0] > 48.0, "{:?}", times.shift_steps);
    assert!(times.pilot_s > 0.0);
    assert!(
        adapted.dec_camera < 0.5 * plain.dec_camera,
        "{adapted:?} vs {plain:?}"
    );
    assert!(
        adapted.dec_camera < 0.03 && adapted.eq4_camera < 0.05,
        "{adapted:?}"
    );
}

/// The build shares the damping levels among worker threads, each on its
/// own copy of the factor, and merges the vectors in level order: the
/// model must not depend on the thread count (up to the rounding of the
/// parallel dense products).
#[test]
fn the_reduced_model_does_not_depend_on_the_thread_count() {
    let (mesh, params) = damped_toy_eye();
    let run = |threads: usize| {
        let opts = ReducedOptions {
            threads,
            ..Default::default()
        };
        let mut rom = ReducedSolver::new(&mesh, params.clone(), &opts).unwrap();
        let out = rom.run(&NoControl, None).unwrap();
        (rom.dimension(), rom.build_times().threads, out.lens_pose)
    };
    let (r1, t1, one) = run(1);
    let (r3, t3, three) = run(3);
    assert_eq!((t1, t3), (1, 3), "three levels on three workers");
    assert_eq!(r1, r3);
    let peak = one.iter().fold(0.0_f64, |m, p| m.max(p.dec_mm.abs()));
    let worst = one
        .iter()
        .zip(&three)
        .fold(0.0_f64, |m, (a, b)| m.max((a.dec_mm - b.dec_mm).abs()));
    assert!(peak > 0.0 && worst <= 1e-9 * peak, "{worst:e} of {peak:e}");
}
