//! Solver inputs at the edges of the scene's ranges (issue 18,
//! deliverable 2): Poisson's ratio at its limit 0.4999 (→ ½, nearly
//! incompressible solids), Young's moduli spanning 10⁶ between regions,
//! the time step at its lower and upper limits, and zero damping. Each
//! scene is valid, so the forward model must start; it then either runs
//! its 40 steps
//! (finite lens poses) or stops with the time, step and region — never a
//! panic or a NaN. The bundled scene's coarse mesh is built once and shared
//! (none of these values changes the geometry).

mod few_steps;

use few_steps::starts_to_solve;
use overshoot_core::mesh::{TriMesh, mesh_for_scene};
use overshoot_core::progress::Progress;
use overshoot_core::scene::keys::set_si;
use overshoot_core::scene::{MeshPreset, Scene};
use std::path::Path;
use std::sync::{Arc, OnceLock};

fn mesh() -> Arc<TriMesh> {
    static MESH: OnceLock<Arc<TriMesh>> = OnceLock::new();
    MESH.get_or_init(|| {
        let scene = Scene::porcine_default();
        Arc::new(
            mesh_for_scene(
                &scene,
                Path::new("."),
                MeshPreset::Coarse,
                &Progress::none(),
            )
            .unwrap(),
        )
    })
    .clone()
}

/// The bundled scene with `values` (dotted key, SI) set, validated.
fn scene_with(values: &[(&str, f64)]) -> Scene {
    values.iter().fold(Scene::porcine_default(), |s, (k, v)| {
        set_si(&s, k, *v).unwrap_or_else(|e| panic!("{k} = {v}: {e}"))
    })
}

/// Steps per run: enough for a blow-up to show (the mesh is shared, so a
/// run is its factorisation and these steps).
const STEPS: usize = 40;

const SOLIDS: [&str; 4] = [
    "materials.cornea",
    "materials.sclera",
    "materials.ciliary_body",
    "materials.lens",
];

#[test]
fn poisson_ratio_at_its_limit_runs_or_stops_with_time_step_and_region() {
    let mut values: Vec<(String, f64)> = SOLIDS
        .iter()
        .map(|m| (format!("{m}.poisson_ratio"), 0.4999))
        .collect();
    values.push(("zonules.poisson_ratio".into(), 0.4999));
    let v: Vec<(&str, f64)> = values.iter().map(|(k, x)| (k.as_str(), *x)).collect();
    starts_to_solve(
        &scene_with(&v),
        Some(mesh()),
        STEPS,
        "ν = 0.4999 everywhere",
    );
}

#[test]
fn moduli_spanning_a_million_run_or_stop_with_time_step_and_region() {
    // Soft zonules against a stiff lens, and the reverse.
    for (soft, stiff) in [("zonules", "materials.lens"), ("materials.lens", "zonules")] {
        let s = scene_with(&[
            (&format!("{soft}.youngs_modulus"), 1e3),
            (&format!("{stiff}.youngs_modulus"), 1e9),
        ]);
        starts_to_solve(
            &s,
            Some(mesh()),
            STEPS,
            &format!("{soft} E = 1 kPa, {stiff} E = 1 GPa"),
        );
    }
    // The ends of the range at once: 1 Pa and 1 TPa.
    let s = scene_with(&[
        ("zonules.youngs_modulus", 1.0),
        ("materials.lens.youngs_modulus", 1e12),
    ]);
    starts_to_solve(&s, Some(mesh()), STEPS, "zonules E = 1 Pa, lens E = 1 TPa");
}

#[test]
fn time_step_at_its_limits_runs_or_stops_with_time_step_and_region() {
    let smallest = scene_with(&[("simulation.time_step", 1e-7)]);
    starts_to_solve(&smallest, Some(mesh()), STEPS, "Δt = 1e-7 s");
    let largest = scene_with(&[
        ("simulation.output_interval", 0.01),
        ("simulation.time_step", 0.01),
    ]);
    starts_to_solve(&largest, Some(mesh()), STEPS, "Δt = 0.01 s");
}

#[test]
fn zero_damping_runs_or_stops_with_time_step_and_region() {
    let base = Scene::porcine_default();
    let keys: Vec<String> = (0..base.damping.points.len())
        .map(|i| format!("damping.points[{i}].value"))
        .collect();
    let values: Vec<(&str, f64)> = keys.iter().map(|k| (k.as_str(), 0.0)).collect();
    starts_to_solve(&scene_with(&values), Some(mesh()), STEPS, "C(t) = 0");
}
