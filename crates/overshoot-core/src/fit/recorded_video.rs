//! The recorded target made from a recording itself (frame folder,
//! multi-page TIFF, MRAW): analysed as `analyze-video` does
//! (`imaging::analyze_recording` with the default options), turned into
//! traces (`imaging::RecordedTraces`) and put on the stop axis by the
//! recording's own P1 track (`signal::align::stop_from_p1`). Frames the
//! detector gave no σ for weigh as σ = 1 mm (i.e. nearly nothing).
//!
//! The CLI's `fit` and `bench fit` and the full-chain fit tests all read
//! recordings through [`RecordedTarget::from_recording`].

use std::path::Path;

use super::scene_fit::RecordedTarget;
use crate::imaging::{
    AnalyzeOptions, Calibration, ImagingError, MetadataOverrides, RecordedTraces,
    analyze_recording, open_video,
};
use crate::signal::SignalError;
use crate::signal::align::{P1StopParams, stop_from_p1};

/// Why a recording gave no fit target.
#[derive(Debug, thiserror::Error)]
pub enum RecordingTargetError {
    #[error("opening the recording {path}: {source}")]
    Open { path: String, source: ImagingError },
    #[error("the traces of {path}: {source}")]
    Traces { path: String, source: SignalError },
    #[error(
        "no stop time from the P1 track of {path} ({source}); analyse it with a stage log first (analyze-video --stage-log) and fit its trace.csv"
    )]
    NoStop { path: String, source: SignalError },
}

/// A recording's target, and the analysis's note when the file ended
/// early (a truncated MRAW: the frames before the cut are used).
pub struct RecordingTarget {
    pub target: RecordedTarget,
    pub truncation_note: Option<String>,
}

impl RecordedTarget {
    /// The Δx trace of the recording at `path` on its stop axis (see the
    /// module doc); `exposure_s` is the camera's exposure of one frame.
    pub fn from_recording(
        path: &Path,
        exposure_s: f64,
    ) -> Result<RecordingTarget, RecordingTargetError> {
        let name = path.display().to_string();
        let mut source = open_video(path, &MetadataOverrides::default()).map_err(|source| {
            RecordingTargetError::Open {
                path: name.clone(),
                source,
            }
        })?;
        let (calibration, _) = Calibration::from_metadata(source.metadata());
        let analysis = analyze_recording(
            source.as_mut(),
            &AnalyzeOptions::default(),
            &mut |_, _| {},
            None,
        );
        let truncation_note = analysis.truncation_note();
        let detections = analysis.into_rows();
        let traces =
            RecordedTraces::from_detections(&detections, &calibration).map_err(|source| {
                RecordingTargetError::Traces {
                    path: name.clone(),
                    source,
                }
            })?;
        let stop = stop_from_p1(&traces.p1_x, &P1StopParams::default()).map_err(|source| {
            RecordingTargetError::NoStop {
                path: name.clone(),
                source,
            }
        })?;
        let target = RecordedTarget {
            times_from_stop_s: traces.dx.t_s.iter().map(|t| t - stop.t_stop_s).collect(),
            p1_mm: traces.p1_x.value_mm.clone(),
            dx_mm: traces.dx.value_mm.clone(),
            sigma_mm: traces
                .sigma_dx_mm
                .iter()
                .map(|s| if s.is_finite() { *s } else { 1.0 })
                .collect(),
            exposure_s,
            source: format!("{name} (stop {} by {})", stop.t_stop_s, stop.method),
        };
        Ok(RecordingTarget {
            target,
            truncation_note,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_recording_is_refused_naming_the_path() {
        let err = match RecordedTarget::from_recording(Path::new("/nonexistent/rec"), 1e-3) {
            Err(e) => e,
            Ok(_) => panic!("a missing folder gave a target"),
        };
        let text = err.to_string();
        assert!(text.contains("/nonexistent/rec"), "{text}");
        assert!(matches!(err, RecordingTargetError::Open { .. }), "{text}");
    }
}
