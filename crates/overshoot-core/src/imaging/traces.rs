//! Detections → traces: the one conversion from per-frame detections to
//! the recorded Δx_P4−P1 and P1 traces (mm at the eye, camera clock), with
//! each frame's standard error and confidence — for the GUI's Analyze, for
//! `overshoot-cli analyze-video` and for the fits' targets.
//!
//! `t_k = start_time_s + index_k / fps`; `Δx_k = dx_px · mm_per_px`,
//! `σ_k = sigma_dx_px · mm_per_px`, `P1_k = x(P1 centre) · mm_per_px`
//! (likewise y, and P4's centre); a rejected frame is NaN in Δx and σ
//! (confidence 0), while a ring found in it keeps its centre (P1 whenever
//! its ring is found, e.g. in a frame rejected for P4).

use serde::Serialize;

use super::detect::FrameDetection;
use super::metadata::Calibration;
use crate::signal::{SignalError, Trace};

/// The traces of one analysed recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordedTraces {
    /// Δx_P4−P1 (mm) at the frame times.
    pub dx: Trace,
    /// Standard error of each Δx (mm; NaN where rejected).
    pub sigma_dx_mm: Vec<f64>,
    /// x of the P1 circle centre (mm, image x scaled to the eye).
    pub p1_x: Trace,
    /// y of the P1 circle centre (mm).
    pub p1_y_mm: Vec<f64>,
    /// x and y of the P4 circle centre (mm; NaN where no P4 ring).
    pub p4_x_mm: Vec<f64>,
    pub p4_y_mm: Vec<f64>,
    /// The detector's confidence per frame (0…1).
    pub confidence: Vec<f64>,
}

impl RecordedTraces {
    /// The traces of `detections` (frame order) with `calibration`.
    pub fn from_detections(
        detections: &[FrameDetection],
        calibration: &Calibration,
    ) -> Result<Self, SignalError> {
        let mm = calibration.mm_per_px();
        let t_s: Vec<f64> = detections
            .iter()
            .map(|d| calibration.frame_time_s(d.index))
            .collect();
        let accepted = |d: &FrameDetection| d.rejection.is_none();
        let col = |f: &dyn Fn(&FrameDetection) -> Option<f64>| -> Vec<f64> {
            detections
                .iter()
                .map(|d| f(d).map_or(f64::NAN, |v| v * mm))
                .collect()
        };
        let dx = col(&|d| d.dx_px);
        let sigma = col(&|d| if accepted(d) { d.sigma_dx_px } else { None });
        let p1_x = col(&|d| d.p1.as_ref().map(|r| r.center_x_px));
        let p1_y = col(&|d| d.p1.as_ref().map(|r| r.center_y_px));
        let p4_x = col(&|d| d.p4.as_ref().map(|r| r.center_x_px));
        let p4_y = col(&|d| d.p4.as_ref().map(|r| r.center_y_px));
        Ok(RecordedTraces {
            dx: Trace::new(t_s.clone(), dx)?,
            sigma_dx_mm: sigma,
            p1_x: Trace::new(t_s, p1_x)?,
            p1_y_mm: p1_y,
            p4_x_mm: p4_x,
            p4_y_mm: p4_y,
            confidence: detections.iter().map(|d| d.confidence).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::Rejection;

    fn detection(index: usize, dx_px: Option<f64>) -> FrameDetection {
        let mut d = FrameDetection::read_error(index, "x".into());
        d.rejection = dx_px.is_none().then(|| Rejection::ReadError("x".into()));
        d.dx_px = dx_px;
        d.sigma_dx_px = dx_px.map(|_| 0.1);
        d.confidence = if dx_px.is_some() { 0.9 } else { 0.0 };
        d
    }

    #[test]
    fn detections_become_traces_in_mm_on_the_camera_clock() {
        let cal = Calibration::study_default(); // 20 µm per pixel at the eye
        let dets = [
            detection(0, Some(10.0)),
            detection(1, None),
            detection(3, Some(-5.0)),
        ];
        let t = RecordedTraces::from_detections(&dets, &cal).unwrap();
        assert_eq!(t.dx.t_s, vec![0.0, 1.0 / 640.0, 3.0 / 640.0]);
        assert!((t.dx.value_mm[0] - 0.2).abs() < 1e-12);
        assert!(t.dx.value_mm[1].is_nan() && t.sigma_dx_mm[1].is_nan());
        assert!((t.dx.value_mm[2] + 0.1).abs() < 1e-12);
        assert!((t.sigma_dx_mm[2] - 0.002).abs() < 1e-12);
        assert_eq!(t.confidence, vec![0.9, 0.0, 0.9]);
        assert!(t.p1_x.value_mm.iter().all(|v| v.is_nan()));
        assert!(t.p4_x_mm.iter().chain(&t.p4_y_mm).all(|v| v.is_nan()));
    }
}
