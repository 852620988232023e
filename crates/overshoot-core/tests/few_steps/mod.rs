//! The check shared by the scene property tests and the solver-edge
//! tests: a scene starts to solve (a few steps of the full model on the
//! coarse preset) and ends with finite lens poses, or stops with the time,
//! step and region of the failure.

use overshoot_core::fsi::NoControl;
use overshoot_core::mesh::TriMesh;
use overshoot_core::model::{ForwardOverrides, ForwardRequest, RunEnd, run_forward};
use overshoot_core::scene::{MeshPreset, Scene};
use std::sync::Arc;

/// Runs `steps` steps of the full model on the coarse preset (or on
/// `mesh`) and checks the outcome: finite poses, or a stop with time, step
/// and region; `what` describes the scene in messages. Prints the outcome
/// (seen with `--nocapture`).
pub fn starts_to_solve(scene: &Scene, mesh: Option<Arc<TriMesh>>, steps: usize, what: &str) {
    let dt = scene.simulation.time_step.si();
    let request = ForwardRequest {
        overrides: ForwardOverrides {
            preset: Some(MeshPreset::Coarse),
            end_s: Some(steps as f64 * dt),
            ..Default::default()
        },
        mesh,
        ..ForwardRequest::new(scene.clone())
    };
    let run = run_forward(&request, &NoControl, &mut |_| {})
        .unwrap_or_else(|e| panic!("{what}: validated, but the model could not start: {e}"));
    match &run.end {
        RunEnd::Complete => {
            assert!(
                !run.output.lens_pose.is_empty(),
                "{what}: no lens pose written"
            );
            let last = run.output.lens_pose.last().map_or(0.0, |p| p.dec_mm);
            eprintln!("{what}: {steps} steps complete, last dec {last:.3e} mm");
            for p in &run.output.lens_pose {
                assert!(
                    [p.t_s, p.dec_mm, p.axial_mm, p.tilt_deg]
                        .iter()
                        .all(|x| x.is_finite()),
                    "{what}: non-finite lens pose {p:?}"
                );
            }
        }
        RunEnd::Failed { message } => {
            eprintln!("{what}: stopped: {message}");
            assert!(
                message.contains("t =") && message.contains("step") && message.contains("region"),
                "{what}: stopped without time, step and region: {message}"
            )
        }
        RunEnd::Cancelled { .. } => panic!("{what}: cancelled without a cancel"),
    }
}
