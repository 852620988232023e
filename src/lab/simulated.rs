//! The simulated side of the lab: a [`Motion`] (from the fast model or a
//! full FE run) as the recording's camera saw it.
//!
//! `model::camera_traces` samples the motion at the recording's frame
//! times mapped onto the motion clock by the stop: recorded frame k at
//! `τ_k = t_k − t_stop,rec` is compared with the motion at
//! `t = t_stop,sim + τ_k + δ` (δ = the lab's alignment offset, shown and
//! editable; the fits' nuisance `stop_offset_s` has the same sense, so a
//! fitted offset can be applied as it is). Each exposure is averaged,
//! each pose traced exactly (P1 and P4 circles through the LED spots).

use overshoot_core::fsi::output::LensPose;
use overshoot_core::fsi::{RotationProfile, from_scene::trapezoid_profile};
use overshoot_core::model::camera::exposed_pose;
use overshoot_core::model::{CameraClock, FastModel, Motion, camera_traces};
use overshoot_core::optics::{EyePose, Prescription, SolverParams};
use overshoot_core::scene::{RotationParams, Scene};
use overshoot_core::signal::Trace;
use overshoot_core::signal::align::on_stop_axis;
use std::sync::Arc;
use std::time::Instant;

/// Which model a simulated trace came from.
#[derive(Clone, Debug, PartialEq)]
pub enum SimSource {
    /// The fast parametric model (its dimension).
    Fast { dimension: usize },
    /// A run of the app's Simulation (its run id): the full FE model, or
    /// the reduced-order model when the Model workspace's "reduced
    /// preview" was on.
    Full {
        run_id: u64,
        reduced_dimension: Option<usize>,
        note: String,
    },
}

impl SimSource {
    pub fn label(&self) -> String {
        match self {
            SimSource::Fast { dimension } => {
                format!("fast parametric model (preview, dimension {dimension})")
            }
            SimSource::Full {
                reduced_dimension: Some(d),
                note,
                ..
            } => format!("reduced-order model run ({d} dimensions){note}"),
            SimSource::Full { note, .. } => format!("full FE run{note}"),
        }
    }
}

/// Where the recorded samples are, for sampling the model at them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Stop-axis time of the first recorded frame (s).
    pub first_tau_s: f64,
    pub fps: f64,
    pub frames: usize,
    /// Exposure of a frame (s).
    pub exposure_s: f64,
    /// Alignment offset δ (s), see the module doc.
    pub offset_s: f64,
}

/// The simulated traces on the stop axis at the recording's frames.
#[derive(Clone, Debug)]
pub struct SimTraces {
    pub source: SimSource,
    /// Δx_P4−P1 (mm) and P1 x (mm) on the stop axis.
    pub dx: Trace,
    pub p1_x: Trace,
    pub motion: Arc<Motion>,
    /// The scene it was simulated for.
    pub scene: Scene,
    pub sampling: Sampling,
    pub failed_frames: usize,
    /// Wall time of the motion (fast model evaluation; 0 for a full run
    /// already done) and of the optics, ms.
    pub motion_ms: f64,
    pub optics_ms: f64,
}

impl SimTraces {
    /// The optics' pose at stop-axis time `tau_s`, exposure-averaged.
    pub fn pose_at(&self, tau_s: f64) -> EyePose {
        exposed_pose(
            &self.motion,
            self.motion.t_stop_s + tau_s + self.sampling.offset_s,
            self.sampling.exposure_s,
        )
    }
}

/// The motion of `scene` on `fast` (the caller checked it represents it).
pub fn fast_motion(fast: &FastModel, scene: &Scene) -> Result<(Motion, f64), String> {
    let clock = Instant::now();
    let motion = fast
        .motion(scene)
        .map_err(|e| format!("refused by the fast model: {e}"))?;
    Ok((motion, clock.elapsed().as_secs_f64() * 1e3))
}

/// The motion of a full run's lens-pose history (the solver's poses, the
/// rotation it was fed, the scene's nominal stop and target angle).
pub fn full_motion(
    scene: &Scene,
    lens_pose: &[LensPose],
    rotation: &RotationProfile,
) -> Result<Motion, String> {
    let RotationParams::Trapezoidal { angle, .. } = &scene.rotation else {
        return Err("the lab compares trapezoidal rotations only (a measured profile has no nominal stop here yet)".into());
    };
    let commanded = trapezoid_profile(&scene.rotation).ok_or("no trapezoid")?;
    let times: Vec<f64> = lens_pose.iter().map(|p| p.t_s).collect();
    let motion = Motion {
        dec_mm: lens_pose.iter().map(|p| p.dec_plus_x_mm()).collect(),
        tilt_deg: lens_pose.iter().map(|p| p.tilt_deg).collect(),
        globe_deg: rotation
            .angles_at(&times)
            .into_iter()
            .map(|a| (a - angle.si()).to_degrees())
            .collect(),
        times_s: times,
        t_stop_s: commanded.end_s(),
        source: "full FE run".into(),
    };
    motion.validate().map_err(|e| e.to_string())?;
    Ok(motion)
}

/// `motion` as the recording's camera saw it (see the module doc).
pub fn sample(
    scene: &Scene,
    motion: Arc<Motion>,
    source: SimSource,
    sampling: Sampling,
    motion_ms: f64,
) -> Result<SimTraces, String> {
    let clock = Instant::now();
    let rx = Prescription::from_scene(scene).map_err(|e| format!("optics: {e}"))?;
    let camera = CameraClock {
        fps: sampling.fps,
        exposure_s: sampling.exposure_s.min(1.0 / sampling.fps),
        first_frame_s: motion.t_stop_s + sampling.first_tau_s + sampling.offset_s,
        frames: sampling.frames,
    };
    let traces = camera_traces(&rx, &motion, &camera, &SolverParams::default())
        .map_err(|e| format!("camera traces: {e}"))?;
    // on the stop axis at the recorded frames' τ: frame k sits at
    // first_tau + k/fps whatever the offset
    let t_ref = traces.t_stop_s + sampling.offset_s;
    Ok(SimTraces {
        source,
        dx: on_stop_axis(&traces.dx, t_ref),
        p1_x: on_stop_axis(&traces.p1_x, t_ref),
        motion,
        scene: scene.clone(),
        sampling,
        failed_frames: traces.failed_frames,
        motion_ms,
        optics_ms: clock.elapsed().as_secs_f64() * 1e3,
    })
}
