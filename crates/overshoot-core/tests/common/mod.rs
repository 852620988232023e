//! Helpers shared by the synthetic-experiment tests.

use overshoot_core::imaging::{Calibration, FrameDetection};
use overshoot_core::signal::align::{P1StopParams, stop_from_p1};
use overshoot_core::signal::{FeatureParams, Features, Trace, compute_features};

/// What `analyze-video` computes blind: the Δx trace on the camera clock,
/// the stop from P1's own track, and the features with the default settings.
pub fn blind_features(dets: &[FrameDetection], cal: &Calibration) -> (f64, Features) {
    let (dx, p1) = dx_and_p1_traces(dets, cal);
    let stop = stop_from_p1(&p1, &P1StopParams::default())
        .unwrap()
        .t_stop_s;
    let f = compute_features(&dx, Some(stop), &FeatureParams::default()).unwrap();
    (stop, f)
}

/// RMS and largest |error| (µm) of the detected Δx against the truth's
/// `(dropped, dx_mm)` per frame, and the frames compared. A dropped (black)
/// frame must be marked, not guessed; every other frame must be accepted.
pub fn dx_errors_um(
    dets: &[FrameDetection],
    truth: &[(bool, Option<f64>)],
    mm_per_px: f64,
) -> (f64, f64, usize) {
    assert_eq!(dets.len(), truth.len());
    let mut errors_um = Vec::new();
    for (d, &(dropped, dx_true)) in dets.iter().zip(truth) {
        if dropped {
            assert!(
                d.dx_px.is_none(),
                "dropped frame {} gave {:?}",
                d.index,
                d.dx_px
            );
            continue;
        }
        let dx_mm = d
            .dx_px
            .unwrap_or_else(|| panic!("frame {} rejected: {:?}", d.index, d.rejection))
            * mm_per_px;
        errors_um.push((dx_mm - dx_true.expect("truth of a kept frame")) * 1e3);
    }
    let n = errors_um.len();
    let rms = (errors_um.iter().map(|e| e * e).sum::<f64>() / n.max(1) as f64).sqrt();
    let worst = errors_um.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    (rms, worst, n)
}

/// The Δx and P1-centre traces (mm, camera clock) of detections, rejected
/// frames as NaN — what `analyze-video` builds first.
pub fn dx_and_p1_traces(dets: &[FrameDetection], cal: &Calibration) -> (Trace, Trace) {
    let mm = cal.mm_per_px();
    let t: Vec<f64> = dets.iter().map(|d| cal.frame_time_s(d.index)).collect();
    let column = |f: &dyn Fn(&FrameDetection) -> Option<f64>| -> Vec<f64> {
        dets.iter()
            .map(|d| f(d).map_or(f64::NAN, |v| v * mm))
            .collect()
    };
    let dx = Trace::new(t.clone(), column(&|d| d.dx_px)).unwrap();
    let p1 = Trace::new(t, column(&|d| d.p1.as_ref().map(|r| r.center_x_px))).unwrap();
    (dx, p1)
}
