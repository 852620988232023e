//! Case files: the shipped benchmark files build exactly the problems of
//! `verification`, and bad files give `file:line:` errors.

use std::path::{Path, PathBuf};

use super::*;
use crate::fem::P2Space;
use crate::fsi::params::{BoundaryCondition, FsiParams, TimeParams};
use crate::mesh::TriMesh;
use crate::verification::{channel_mesh, eye_checks, spin_up, turek_hron};

pub(crate) fn benchmark_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/benchmarks")
        .join(name)
}

fn load(name: &str) -> Case {
    Case::load(&benchmark_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Conditions sorted by boundary name (the file lists them in mesh order).
fn sorted(mut p: FsiParams) -> FsiParams {
    p.boundary_conditions
        .sort_by(|a: &BoundaryCondition, b| a.boundary().cmp(b.boundary()));
    p
}

fn assert_same(case: &Case, mesh: &TriMesh, params: FsiParams, space: &P2Space) {
    assert_eq!(&case.mesh.nodes, &mesh.nodes, "mesh nodes");
    assert_eq!(&case.mesh.triangles, &mesh.triangles, "mesh triangles");
    assert_eq!(
        &case.mesh.boundary_edges, &mesh.boundary_edges,
        "boundary edges"
    );
    assert_eq!(
        case.mesh
            .regions
            .iter()
            .map(|r| &r.name)
            .collect::<Vec<_>>(),
        mesh.regions.iter().map(|r| &r.name).collect::<Vec<_>>()
    );
    assert_eq!(sorted(case.params.clone()), sorted(params));
    assert_eq!(
        case.space.dof_coords, space.dof_coords,
        "P2 nodes (curved walls)"
    );
}

#[test]
fn cfd_files_build_the_benchmark_problems() {
    for (file, mean) in [("turek_hron_cfd1.toml", 0.2), ("turek_hron_cfd2.toml", 1.0)] {
        let case = load(file);
        let mesh =
            channel_mesh::channel_mesh(channel_mesh::ChannelResolution::cfd(), false).unwrap();
        let mut params = turek_hron::channel_params(mean, false);
        // the steady solver ignores time stepping; the file carries none
        params.time = case.params.time.clone();
        assert_eq!(
            case.mode,
            SolveMode::Steady {
                max_iterations: 30,
                tolerance: 1e-10
            }
        );
        assert_same(&case, &mesh, params, &turek_hron::curved_space(&mesh));
        assert_eq!(case.force_groups[0].boundaries, ["cylinder", "bar"]);
    }
}

#[test]
fn fsi1_file_builds_the_benchmark_problem() {
    let case = load("turek_hron_fsi1.toml");
    let res = channel_mesh::ChannelResolution::cfd();
    let mesh = channel_mesh::channel_mesh(res, true).unwrap();
    let mut params = turek_hron::fsi1_params(0.005, 12.0, 0.6);
    // the steady FSI solver ignores time stepping; the file carries none
    params.time = case.params.time.clone();
    assert_eq!(
        case.mode,
        SolveMode::SteadyFsi(crate::fsi::steady_fsi::SteadyFsiControls {
            max_iterations: 40,
            tolerance: 1e-6,
            initial_relaxation: 0.5,
            ..Default::default()
        })
    );
    assert_same(&case, &mesh, params, &turek_hron::curved_space(&mesh));
}

#[test]
fn spin_up_file_builds_the_benchmark_problem() {
    let case = load("spin_up.toml");
    let (mesh, params) = spin_up::case(16, 5e-4, 0.1);
    assert_same(&case, &mesh, params, &P2Space::new(&mesh));
}

#[test]
fn toy_eye_file_builds_the_benchmark_problem() {
    let case = load("toy_eye.toml");
    let mesh = eye_checks::toy_eye_mesh(16);
    let mut params = eye_checks::toy_eye_params(
        eye_checks::lens_material(),
        crate::fsi::RotationProfile::default(),
        0.33,
        0.5,
    );
    params.damping = Some(eye_checks::lens_damping());
    assert_same(&case, &mesh, params, &P2Space::new(&mesh));
}

/// A small valid case to mutate in the error tests.
const SMALL: &str = r#"format = 1
name = "channel"

[mesh]
source = "rectangle"
width = "2 m"
height = "1 m"
cells_x = 4
cells_y = 2

[regions.domain]
material = "fluid"
density = "1 kg/m^3"
viscosity = "1 Pa*s"

[boundaries.left]
condition = "velocity"
profile = "parabolic"
peak = "1.5 m/s"
direction = [1.0, 0.0]

[boundaries.right]
condition = "traction_free"

[boundaries.top]
condition = "no_slip"

[boundaries.bottom]
condition = "no_slip"

[time]
mode = "transient"
step = "0.1 s"
end = "0.2 s"
output_interval = "0.1 s"
"#;

fn err(text: &str) -> String {
    Case::from_toml_str(text, Path::new("bad.toml"))
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

#[test]
fn small_case_builds_with_mean_from_peak() {
    let c = Case::from_toml_str(SMALL, Path::new("small.toml")).unwrap();
    let bc = c
        .params
        .boundary_conditions
        .iter()
        .find(|b| b.boundary() == "left")
        .unwrap();
    match bc {
        BoundaryCondition::Velocity { profile, .. } => assert_eq!(
            *profile,
            crate::fsi::params::VelocityProfile::Parabolic {
                mean_m_s: 1.0,
                direction: [1.0, 0.0]
            }
        ),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        c.params.time,
        TimeParams {
            dt_s: 0.1,
            end_s: 0.2,
            output_interval_s: 0.1,
            theta: 0.5
        }
    );
}

#[test]
fn unknown_key_names_file_and_line() {
    let text = SMALL.replace("cells_y = 2", "cells_y = 2\ncels_z = 3");
    let e = err(&text);
    assert!(e.starts_with("bad.toml:"), "{e}");
    assert!(e.contains("cels_z"), "{e}");
    // an unknown key in a plain table is pinned to its own line
    let text = SMALL.replace("[time]", "[physics]\nconvektion = true\n\n[time]");
    let e = err(&text);
    let line = text
        .lines()
        .position(|l| l.starts_with("convektion"))
        .unwrap()
        + 1;
    assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
}

#[test]
fn wrong_unit_is_refused_with_the_accepted_ones() {
    let text = SMALL.replace("peak = \"1.5 m/s\"", "peak = \"1.5 Pa\"");
    let e = err(&text);
    assert!(e.starts_with("bad.toml:"), "{e}");
    assert!(e.contains("m/s") && e.contains("velocity"), "{e}");
}

#[test]
fn unknown_tags_list_the_mesh_ones() {
    let text = SMALL.replace("[boundaries.top]", "[boundaries.lid]");
    let e = err(&text);
    let line = text.lines().position(|l| l == "[boundaries.lid]").unwrap() + 1;
    assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
    assert!(
        e.contains("`lid`") && e.contains("bottom, right, top, left"),
        "{e}"
    );
    let text = format!("{SMALL}\n[regions.lens]\nmaterial = \"rigid\"\n");
    let e = err(&text);
    let line = text.lines().position(|l| l == "[regions.lens]").unwrap() + 1;
    assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
    assert!(
        e.contains("`lens`") && e.contains("mesh regions: domain"),
        "{e}"
    );
}

#[test]
fn missing_condition_is_an_error() {
    let text = SMALL.replace("[boundaries.top]\ncondition = \"no_slip\"\n", "");
    let e = err(&text);
    assert!(e.starts_with("bad.toml:4:"), "points at [mesh]: {e}");
    assert!(
        e.contains("boundary `top`") && e.contains("[boundaries.top]"),
        "{e}"
    );
}

#[test]
fn out_of_range_values_name_their_key() {
    let text = SMALL.replace("end = \"0.2 s\"", "end = \"0.01 s\"");
    let e = err(&text);
    let line = text.lines().position(|l| l.starts_with("end =")).unwrap() + 1;
    assert!(e.starts_with(&format!("bad.toml:{line}: time.end")), "{e}");
    let text = SMALL.replace("direction = [1.0, 0.0]", "direction = [1.0, 1.0]");
    assert!(err(&text).contains("not a unit vector"));
    let text = format!(
        "{SMALL}\n[[references]]\nquantity = \"forces.body.drag_n_per_m\"\nvalue = 1.0\ntolerance = 0.1\n"
    );
    let e = err(&text);
    assert!(e.contains("not a result of this case"), "{e}");
    assert!(err(&SMALL.replace("format = 1", "format = 2")).contains("format 2"));
}

/// A case nobody here wrote: the lid-driven cavity on a hand-written Gmsh
/// geometry, against Ghia, Ghia & Shin (1982), Re = 100 (14 centreline values).
///
/// Measured (23 454 unknowns, 6 Newton steps): the 8 u values within 2.2 %,
/// the 6 v values within 4.7 % (worst on the right-hand v peak, x = 0.906),
/// hence the 5 % tolerance in the case file; Ghia's 129 × 129 second-order
/// values are themselves a few per cent off finer solutions there.
#[test]
fn lid_driven_cavity_matches_ghia() {
    let case = load("lid_driven_cavity.toml");
    assert!(case.references.len() >= 14);
    let run = run_case(&case, &crate::fsi::NoControl, &mut |_| {}).unwrap();
    let mut worst: f64 = 0.0;
    for c in &run.references {
        eprintln!("{c}");
        worst = worst.max(c.relative_error.abs());
    }
    eprintln!(
        "cavity: {} unknowns, {} Newton iterations, worst {:.2} %",
        run.output.stats.n_unknowns,
        run.steady.unwrap().iterations,
        100.0 * worst
    );
    assert!(
        run.references.iter().all(|c| c.within_tolerance),
        "worst {worst}"
    );
}

/// A second externally meshed case: the DFG benchmark 2D-1 (Schäfer &
/// Turek 1996, Re = 20) on a Gmsh mesh of the published geometry.
///
/// Measured (24 089 unknowns, 7 Newton steps): c_D 5.57936 (−0.003 %),
/// c_L 0.010663 (+0.42 %) against 5.57954 / 0.010619.
#[test]
fn dfg_2d1_cylinder_matches_schafer_turek() {
    let case = load("dfg_2d1_cylinder.toml");
    let run = run_case(&case, &crate::fsi::NoControl, &mut |_| {}).unwrap();
    let err = |k: &str| {
        let c = run.references.iter().find(|c| c.quantity == k).unwrap();
        eprintln!("{c}");
        c.relative_error.abs()
    };
    assert!(err("forces.cylinder.drag_n_per_m") < 0.002);
    assert!(err("forces.cylinder.lift_n_per_m") < 0.02);
    assert!(run.references.iter().all(|c| c.within_tolerance));
}

/// `steady_fsi` refuses meshes without a solid and rotating frames, naming the key.
#[test]
fn steady_fsi_mode_is_checked() {
    let text = SMALL.replace(
        "mode = \"transient\"\nstep = \"0.1 s\"\nend = \"0.2 s\"\noutput_interval = \"0.1 s\"",
        "mode = \"steady_fsi\"",
    );
    let e = err(&text);
    let line = text.lines().position(|l| l.starts_with("mode =")).unwrap() + 1;
    assert!(e.starts_with(&format!("bad.toml:{line}: time.mode")), "{e}");
    assert!(e.contains("solid region"), "{e}");
    let e = err(&text.replace(
        "mode = \"steady_fsi\"",
        "mode = \"steady_fsi\"\nrelaxation = 1.5",
    ));
    assert!(e.contains("time.relaxation"), "{e}");
}

#[test]
fn pretension_and_geometric_nonlinearity_reach_the_params() {
    let text = std::fs::read_to_string(benchmark_path("toy_eye.toml")).unwrap();
    let with = text
        .replace(
            "young_modulus = \"950 kPa\"\npoisson_ratio = 0.49\ndensity = \"1000 kg/m^3\"",
            "young_modulus = \"950 kPa\"\npoisson_ratio = 0.49\ndensity = \"1000 kg/m^3\"\npretension = \"20 kPa\"",
        )
        .replace("[physics]", "[physics]\ngeometric_nonlinearity = true");
    assert_ne!(
        with, text,
        "the toy eye file has the zonule block and [physics]"
    );
    let c = Case::from_toml_str(&with, &benchmark_path("toy_eye.toml")).unwrap();
    assert_eq!(
        c.params.prestress,
        vec![crate::fsi::params::RegionPrestress {
            region: "zonules".into(),
            stress_pa: 20e3
        }]
    );
    assert!(c.params.geometric_nonlinearity);
    let plain = Case::from_toml_str(&text, &benchmark_path("toy_eye.toml")).unwrap();
    assert!(plain.params.prestress.is_empty() && !plain.params.geometric_nonlinearity);
    // a compression is refused, naming the key
    let bad = with.replace("pretension = \"20 kPa\"", "pretension = \"-5 kPa\"");
    let e = Case::from_toml_str(&bad, Path::new("bad.toml"))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("regions.zonules.pretension"), "{e}");
}

/// Turek–Hron CSM1 from its case file (gravity ramped on, St. Venant–
/// Kirchhoff, LU): both tip references within their 1 % (measured 0.36 %
/// and 0.20 %, see `verification::turek_hron_csm`).
#[test]
fn csm1_file_meets_its_references() {
    let case = load("turek_hron_csm1.toml");
    assert!(case.params.geometric_nonlinearity);
    let g = case.params.gravity.as_ref().expect("gravity");
    assert_eq!((g.accel_m_s2, g.ramp_s), ([0.0, -2.0], 2.0));
    let run = run_case(&case, &crate::fsi::NoControl, &mut |_| {}).unwrap();
    for c in &run.references {
        eprintln!("{c}");
    }
    assert_eq!(run.references.len(), 2);
    assert!(run.references.iter().all(|c| c.within_tolerance));
}

/// The steady modes refuse what they do not model (large strains, body
/// forces), naming the key, instead of ignoring it.
#[test]
fn steady_modes_refuse_geometric_nonlinearity_and_gravity() {
    let text = std::fs::read_to_string(benchmark_path("turek_hron_fsi1.toml")).unwrap();
    for (add, key) in [
        (
            "geometric_nonlinearity = true",
            "physics.geometric_nonlinearity",
        ),
        (
            "gravity = [\"0 m/s^2\", \"-9.81 m/s^2\"]",
            "physics.gravity",
        ),
    ] {
        let e = err(&text.replace("[physics]", &format!("[physics]\n{add}")));
        assert!(e.contains(key) && e.contains("transient"), "{e}");
    }
}
