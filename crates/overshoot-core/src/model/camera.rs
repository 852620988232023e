//! The motion as the camera records it: exact-optics Δx_P4−P1 and P1 at
//! the camera's frame times.
//!
//! For each frame k at `t_k = first_frame_s + k / fps` (motion clock) the
//! lens pose and globe angle are averaged over the exposure
//! `[t_k − e/2, t_k + e/2]` (box filter, [`EXPOSURE_SUBSAMPLES`] samples of
//! the linearly interpolated motion) and traced exactly
//! (`optics::trace_pattern`: every LED's P1 and P4 ray, a circle fitted
//! through each image's spots, as the recording's analysis does):
//!
//! ```text
//! Δx_k = x(P4 centre) − x(P1 centre),   P1_k = x(P1 centre)   (mm, world x at the eye)
//! ```
//!
//! Averaging the pose rather than the traced positions is exact to the
//! optics' nonlinearity over one exposure (the eq. 4 plane holds to
//! R² = 0.9999 over ±4°, ±1 mm; one exposure spans a few µm): the
//! difference is below 10⁻³ µm on the porcine run. A frame whose P1 or
//! P4 cannot be fitted (fewer than three spots) is NaN in both traces and
//! counted in [`SimulatedTraces::failed_frames`].

use serde::Serialize;

use crate::optics::{EyePose, Prescription, PurkinjeImage, SolverParams, trace_pattern};
use crate::signal::Trace;

use super::error::ModelError;
use super::motion::Motion;

/// Sub-samples of the exposure box filter.
pub const EXPOSURE_SUBSAMPLES: usize = 8;

/// The frame times of a camera, on the motion clock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CameraClock {
    pub fps: f64,
    /// Exposure per frame (s), at most one frame time.
    pub exposure_s: f64,
    /// Motion-clock time of frame 0 (s).
    pub first_frame_s: f64,
    pub frames: usize,
}

impl CameraClock {
    /// Every frame of a camera at `fps` whose exposure lies inside
    /// `[from_s, to_s]`, on the grid `k / fps` (the study's camera with
    /// frame 0 at the start of the rotation).
    pub fn covering(fps: f64, exposure_s: f64, from_s: f64, to_s: f64) -> Result<Self, ModelError> {
        let clock = CameraClock {
            fps,
            exposure_s,
            first_frame_s: 0.0,
            frames: 0,
        };
        clock.check()?;
        let frame_s = 1.0 / fps;
        let first = ((from_s + 0.5 * exposure_s) / frame_s).ceil();
        let last = ((to_s - 0.5 * exposure_s) / frame_s).floor();
        if last.is_nan() || first.is_nan() || last < first {
            return Err(ModelError::BadCamera(format!(
                "no frame of {fps} fps with {exposure_s} s exposure fits inside {from_s}…{to_s} s"
            )));
        }
        Ok(CameraClock {
            first_frame_s: first * frame_s,
            frames: (last - first) as usize + 1,
            ..clock
        })
    }

    /// Motion-clock time of frame `k` (s).
    pub fn frame_time_s(&self, k: usize) -> f64 {
        self.first_frame_s + k as f64 / self.fps
    }

    pub fn frame_times_s(&self) -> Vec<f64> {
        (0..self.frames).map(|k| self.frame_time_s(k)).collect()
    }

    fn check(&self) -> Result<(), ModelError> {
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(ModelError::BadCamera(format!(
                "frame rate {} fps must be finite and > 0",
                self.fps
            )));
        }
        if !(self.exposure_s >= 0.0 && self.exposure_s <= 1.0 / self.fps * (1.0 + 1e-9)) {
            return Err(ModelError::BadCamera(format!(
                "exposure {} s must be in [0, 1/fps = {} s]",
                self.exposure_s,
                1.0 / self.fps
            )));
        }
        Ok(())
    }
}

/// Camera-sampled traces of a simulated run (motion clock).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulatedTraces {
    /// Exact Δx_P4−P1 (mm), NaN where a pattern could not be fitted.
    pub dx: Trace,
    /// x of the P1 circle centre (mm, world x at the eye).
    pub p1_x: Trace,
    /// Exposure-averaged globe angle per frame (deg, 0 facing the camera).
    pub globe_deg: Vec<f64>,
    /// The nominal stop of the rotation on the same clock (s).
    pub t_stop_s: f64,
    pub failed_frames: usize,
}

/// The exposure-averaged pose of frame time `t_s`.
pub fn exposed_pose(motion: &Motion, t_s: f64, exposure_s: f64) -> EyePose {
    if exposure_s <= 0.0 {
        return motion.pose_at(t_s);
    }
    let n = EXPOSURE_SUBSAMPLES as f64;
    let (mut tilt, mut dec, mut globe) = (0.0, 0.0, 0.0);
    for j in 0..EXPOSURE_SUBSAMPLES {
        let p = motion.pose_at(t_s - 0.5 * exposure_s + (j as f64 + 0.5) * exposure_s / n);
        tilt += p.lens.tilt_rad;
        dec += p.lens.decentration_m;
        globe += p.globe_rad;
    }
    EyePose::from_deg_mm(
        (tilt / n).to_degrees(),
        dec / n * 1e3,
        (globe / n).to_degrees(),
    )
}

/// Traces `motion` at the frames of `camera` (see the module doc).
pub fn camera_traces(
    rx: &Prescription,
    motion: &Motion,
    camera: &CameraClock,
    params: &SolverParams,
) -> Result<SimulatedTraces, ModelError> {
    camera.check()?;
    motion.validate()?;
    let times = camera.frame_times_s();
    let images = [PurkinjeImage::P1, PurkinjeImage::P4];
    let (mut dx, mut p1, mut globe) = (
        Vec::with_capacity(times.len()),
        Vec::with_capacity(times.len()),
        Vec::with_capacity(times.len()),
    );
    let mut failed = 0;
    for &t in &times {
        let pose = exposed_pose(motion, t, camera.exposure_s);
        let pattern = trace_pattern(rx, &pose, &images, params);
        match (
            pattern.center_m(PurkinjeImage::P1),
            pattern.center_m(PurkinjeImage::P4),
        ) {
            (Ok(a), Ok(b)) => {
                dx.push((b[0] - a[0]) * 1e3);
                p1.push(a[0] * 1e3);
            }
            _ => {
                dx.push(f64::NAN);
                p1.push(f64::NAN);
                failed += 1;
            }
        }
        globe.push(pose.globe_rad.to_degrees());
    }
    Ok(SimulatedTraces {
        dx: Trace::new(times.clone(), dx)?,
        p1_x: Trace::new(times, p1)?,
        globe_deg: globe,
        t_stop_s: motion.t_stop_s,
        failed_frames: failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn covering_keeps_whole_exposures_inside_the_span() {
        let c = CameraClock::covering(640.0, 1.0 / 640.0, 0.0, 0.1).unwrap();
        assert!(c.first_frame_s - 0.5 / 640.0 >= 0.0);
        let last = c.frame_time_s(c.frames - 1);
        assert!(last + 0.5 / 640.0 <= 0.1 + 1e-12);
        assert!(last + 1.5 / 640.0 > 0.1);
        assert!(CameraClock::covering(0.0, 0.0, 0.0, 1.0).is_err());
        assert!(CameraClock::covering(640.0, 0.01, 0.0, 1.0).is_err());
    }

    /// A lens at rest on a globe at rest: the camera trace is the exact
    /// trace of that pose at every frame; a lens decentred along +x moves Δx
    /// by ≈ +1.2 mm per mm (this project's c_dec, docs/optics.md: the
    /// study's −1.097 has the opposite x sense) and leaves P1 alone.
    #[test]
    fn a_still_pose_traces_to_the_exact_pattern_at_every_frame() {
        let rx = Prescription::from_scene(&Scene::porcine_default()).unwrap();
        let still = |dec_mm: f64| Motion {
            times_s: vec![0.0, 0.05],
            dec_mm: vec![dec_mm; 2],
            tilt_deg: vec![0.0; 2],
            globe_deg: vec![0.0; 2],
            t_stop_s: 0.0,
            source: "given".into(),
        };
        let cam = CameraClock::covering(640.0, 1.0 / 640.0, 0.0, 0.05).unwrap();
        let p = SolverParams::default();
        let a = camera_traces(&rx, &still(0.0), &cam, &p).unwrap();
        let b = camera_traces(&rx, &still(0.01), &cam, &p).unwrap();
        assert_eq!(a.failed_frames, 0);
        assert_eq!(a.dx.len(), cam.frames);
        let slope = (b.dx.value_mm[3] - a.dx.value_mm[3]) / 0.01;
        assert!((1.1..1.3).contains(&slope), "Δx slope {slope} mm/mm");
        assert!((b.p1_x.value_mm[3] - a.p1_x.value_mm[3]).abs() < 1e-9);
        let exact = trace_pattern(
            &rx,
            &EyePose::from_deg_mm(0.0, 0.01, 0.0),
            &[PurkinjeImage::P1, PurkinjeImage::P4],
            &p,
        )
        .dx_p4_p1_m()
        .unwrap();
        assert!((b.dx.value_mm[0] - exact * 1e3).abs() < 1e-9);
    }
}
