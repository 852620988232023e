//! How far one lens-pose history lies from a reference history — the
//! measure of the time-step and damping-split convergence studies.
//!
//! Peak values alone hide errors: two runs can agree on the largest
//! decentration to 0.5 % while their histories differ by a third of it
//! (a fast zonule mode whose phase drifts). So each quantity
//! (decentration, tilt, the eq. 4 proxy) is compared over the whole
//! history, as the largest absolute difference divided by the reference's
//! largest magnitude, in two ways:
//!
//! * **raw**: at the reference's sample times, the run linearly
//!   interpolated;
//! * **camera**: as the study's camera would see both — each history
//!   averaged over the exposure (box filter, 16 sub-samples) at every frame
//!   time `k / fps` inside both runs. This is the figure that matters for a
//!   comparison with a recording.

use serde::Serialize;

use crate::fsi::output::LensPose;
use crate::study::porcine::eq4_dx_p4_p1_mm;

/// Largest differences of a run from a reference, as fractions of the
/// reference's largest magnitude.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct HistoryDeviation {
    pub dec_raw: f64,
    pub tilt_raw: f64,
    pub eq4_raw: f64,
    pub dec_camera: f64,
    pub tilt_camera: f64,
    pub eq4_camera: f64,
}

/// The camera a comparison imitates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSampling {
    pub fps: f64,
    /// Exposure (s), at most one frame time.
    pub exposure_s: f64,
}

impl Default for CameraSampling {
    /// The study's camera: 640 fps, full-frame exposure.
    fn default() -> Self {
        Self {
            fps: 640.0,
            exposure_s: 1.0 / 640.0,
        }
    }
}

/// One sampled history `(t, y)`, times increasing.
struct Series<'a> {
    t: &'a [f64],
    y: Vec<f64>,
}

impl Series<'_> {
    /// Linear interpolation, clamped to the end values.
    fn at(&self, t: f64) -> f64 {
        let k = self.t.partition_point(|&s| s < t);
        if k == 0 {
            return self.y[0];
        }
        if k >= self.t.len() {
            return self.y[self.y.len() - 1];
        }
        let (t0, t1) = (self.t[k - 1], self.t[k]);
        let a = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        self.y[k - 1] * (1.0 - a) + self.y[k] * a
    }

    fn exposed(&self, t_frame: f64, exposure_s: f64) -> f64 {
        const SUB: usize = 16;
        (0..SUB)
            .map(|j| {
                self.at(t_frame - 0.5 * exposure_s + (j as f64 + 0.5) * exposure_s / SUB as f64)
            })
            .sum::<f64>()
            / SUB as f64
    }
}

fn relative(max_diff: f64, scale: f64) -> f64 {
    if scale > 0.0 {
        max_diff / scale
    } else {
        max_diff
    }
}

/// The deviations of `run` from `reference` (see the module doc). Both
/// histories need at least two samples; times past the shorter one are
/// not compared.
pub fn pose_deviation(
    run: &[LensPose],
    reference: &[LensPose],
    camera: CameraSampling,
) -> Option<HistoryDeviation> {
    if run.len() < 2 || reference.len() < 2 {
        return None;
    }
    let t_run: Vec<f64> = run.iter().map(|p| p.t_s).collect();
    let t_ref: Vec<f64> = reference.iter().map(|p| p.t_s).collect();
    let t_end = t_run[t_run.len() - 1].min(t_ref[t_ref.len() - 1]);
    let t_start = t_run[0].max(t_ref[0]);
    let quantities: [fn(&LensPose) -> f64; 3] = [
        |p| p.dec_mm,
        |p| p.tilt_deg,
        |p| eq4_dx_p4_p1_mm(p.tilt_deg, p.dec_mm),
    ];
    let mut raw = [0.0; 3];
    let mut camera_dev = [0.0; 3];
    let frame_s = 1.0 / camera.fps;
    let first_frame = ((t_start + 0.5 * camera.exposure_s) / frame_s).ceil() as i64;
    let last_frame = ((t_end - 0.5 * camera.exposure_s) / frame_s).floor() as i64;
    for (q, f) in quantities.iter().enumerate() {
        let a = Series {
            t: &t_run,
            y: run.iter().map(f).collect(),
        };
        let b = Series {
            t: &t_ref,
            y: reference.iter().map(f).collect(),
        };
        let scale = b.y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let d_raw = t_ref
            .iter()
            .zip(&b.y)
            .filter(|(t, _)| **t <= t_end)
            .fold(0.0_f64, |m, (&t, &yb)| m.max((a.at(t) - yb).abs()));
        raw[q] = relative(d_raw, scale);
        let mut cam_scale = 0.0_f64;
        let mut d_cam = 0.0_f64;
        for k in first_frame..=last_frame {
            let t = k as f64 * frame_s;
            let yb = b.exposed(t, camera.exposure_s);
            cam_scale = cam_scale.max(yb.abs());
            d_cam = d_cam.max((a.exposed(t, camera.exposure_s) - yb).abs());
        }
        camera_dev[q] = relative(d_cam, cam_scale);
    }
    Some(HistoryDeviation {
        dec_raw: raw[0],
        tilt_raw: raw[1],
        eq4_raw: raw[2],
        dec_camera: camera_dev[0],
        tilt_camera: camera_dev[1],
        eq4_camera: camera_dev[2],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(dt: f64, end: f64, f: impl Fn(f64) -> (f64, f64)) -> Vec<LensPose> {
        (0..=((end / dt).round() as usize))
            .map(|k| {
                let t = k as f64 * dt;
                let (dec_mm, tilt_deg) = f(t);
                LensPose {
                    t_s: t,
                    dec_mm,
                    axial_mm: 0.0,
                    tilt_deg,
                }
            })
            .collect()
    }

    #[test]
    fn identical_histories_deviate_by_nothing_and_a_phase_shift_is_seen() {
        let w = 2.0 * std::f64::consts::PI * 60.0;
        let reference = history(1e-4, 0.2, |t| (0.02 * (w * t).sin(), 0.9 * (w * t).cos()));
        // the same signal on a coarser grid: only interpolation error
        let same = history(4e-4, 0.2, |t| (0.02 * (w * t).sin(), 0.9 * (w * t).cos()));
        let d = pose_deviation(&same, &reference, CameraSampling::default()).unwrap();
        assert!(d.dec_raw < 0.01 && d.tilt_raw < 0.01, "{d:?}");
        // a 5 % phase lag of a sine differs by ≈ 2π·0.05 ≈ 31 % of its peak
        let lag = history(1e-4, 0.2, |t| {
            let s = w * t - 0.05 * 2.0 * std::f64::consts::PI;
            (0.02 * s.sin(), 0.9 * s.cos())
        });
        let d = pose_deviation(&lag, &reference, CameraSampling::default()).unwrap();
        assert!((d.dec_raw - 0.313).abs() < 0.01, "{d:?}");
        // the camera's 1/640 s exposure barely attenuates 60 Hz: same figure
        assert!((d.dec_camera - 0.313).abs() < 0.02, "{d:?}");
    }

    #[test]
    fn the_camera_averages_out_a_fast_wiggle() {
        let slow = |t: f64| 0.02 * (2.0 * std::f64::consts::PI * 10.0 * t).sin();
        let reference = history(1e-4, 0.2, |t| (slow(t), 0.0));
        // a 640 Hz wiggle: one period per exposure, invisible to the camera
        let wiggly = history(1e-5, 0.2, |t| {
            (
                slow(t) + 0.004 * (2.0 * std::f64::consts::PI * 640.0 * t).sin(),
                0.0,
            )
        });
        let d = pose_deviation(&wiggly, &reference, CameraSampling::default()).unwrap();
        assert!((d.dec_raw - 0.2).abs() < 0.01, "{d:?}");
        assert!(d.dec_camera < 0.01, "{d:?}");
        assert!(pose_deviation(&wiggly[..1], &reference, CameraSampling::default()).is_none());
    }
}
