//! The recorded side of the lab: the Experiment tab's analysis on the stop
//! axis (`signal::align::on_stop_axis` with the stop found from the
//! recording's P1 track), and the fit target made from it exactly as
//! `overshoot-cli fit` makes it from a recording.

use super::simulated::Sampling;
use crate::experiment_view::analysis::AnalysisResult;
use overshoot_core::fit::scene_fit::RecordedTarget;
use overshoot_core::signal::Trace;
use overshoot_core::signal::align::on_stop_axis;

/// The analysed recording on the stop axis.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// Δx_P4−P1 (mm), NaN at rejected frames.
    pub dx: Trace,
    /// σ of each Δx (mm; NaN where rejected).
    pub sigma_mm: Vec<f64>,
    /// x of the P1 circle centre (mm at the eye).
    pub p1_x: Trace,
    /// The detector's confidence per frame (0…1; 0 where rejected).
    pub confidence: Vec<f64>,
    /// Frame index of each sample.
    pub frame_index: Vec<usize>,
    /// The recording's stop on its camera clock (s), if found.
    pub t_stop_s: Option<f64>,
    pub fps: f64,
    /// Why there is no stop axis, when there is none.
    pub note: Option<String>,
    /// Where it came from.
    pub source: String,
}

impl Recorded {
    /// From the Experiment tab's analysis (times from frame 0 when no stop
    /// was found: the note says so).
    pub fn from_analysis(a: &AnalysisResult, source: String) -> Self {
        let t_stop = a.t_stop_s.unwrap_or(0.0);
        let rejected: Vec<bool> = a.detections.iter().map(|d| d.rejection.is_some()).collect();
        Self {
            dx: on_stop_axis(&a.traces.dx, t_stop),
            sigma_mm: a.traces.sigma_dx_mm.clone(),
            p1_x: on_stop_axis(&a.traces.p1_x, t_stop),
            confidence: a
                .traces
                .confidence
                .iter()
                .zip(rejected.iter().chain(std::iter::repeat(&false)))
                .map(|(&c, &r)| if r { 0.0 } else { c })
                .collect(),
            frame_index: a.detections.iter().map(|d| d.index).collect(),
            t_stop_s: a.t_stop_s,
            fps: a.calibration.fps,
            note: a.stop_note.clone(),
            source,
        }
    }

    pub fn len(&self) -> usize {
        self.dx.t_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.dx.t_s.is_empty()
    }

    /// First and last stop-axis times (s).
    pub fn span_s(&self) -> Option<(f64, f64)> {
        Some((*self.dx.t_s.first()?, *self.dx.t_s.last()?))
    }

    /// Where the model must be sampled to meet these frames.
    pub fn sampling(&self, exposure_s: f64, offset_s: f64) -> Option<Sampling> {
        let (a, b) = self.span_s()?;
        let frames = ((b - a) * self.fps).round() as usize + 1;
        Some(Sampling {
            first_tau_s: a,
            fps: self.fps,
            frames,
            exposure_s,
            offset_s,
        })
    }

    /// The sample nearest to stop-axis time `tau_s`.
    pub fn nearest_sample(&self, tau_s: f64) -> Option<usize> {
        let t = &self.dx.t_s;
        if t.is_empty() || !tau_s.is_finite() {
            return None;
        }
        let k = t.partition_point(|&s| s < tau_s);
        Some(match k {
            0 => 0,
            k if k >= t.len() => t.len() - 1,
            k if (t[k] - tau_s).abs() < (tau_s - t[k - 1]).abs() => k,
            k => k - 1,
        })
    }

    /// The fit target, as `overshoot-cli fit` builds it from a recording:
    /// σ of a rejected frame set to 1 mm (its NaN Δx leaves it out anyway).
    pub fn target(&self, exposure_s: f64) -> RecordedTarget {
        RecordedTarget {
            times_from_stop_s: self.dx.t_s.clone(),
            dx_mm: self.dx.value_mm.clone(),
            sigma_mm: self
                .sigma_mm
                .iter()
                .map(|s| if s.is_finite() { *s } else { 1.0 })
                .collect(),
            p1_mm: self.p1_x.value_mm.clone(),
            exposure_s,
            source: self.source.clone(),
        }
    }
}

/// `value − model` at the recorded samples: the model sampled on the
/// recording's uniform clock from `first_tau_s` ([`Sampling`]).
pub fn residual(recorded: &Trace, model: &Trace, fps: f64) -> Trace {
    let first = model.t_s.first().copied().unwrap_or(0.0);
    let value_mm = recorded
        .t_s
        .iter()
        .zip(&recorded.value_mm)
        .map(|(&t, &v)| {
            let k = ((t - first) * fps).round();
            if k < 0.0 {
                return f64::NAN;
            }
            model
                .value_mm
                .get(k as usize)
                .filter(|_| (model.t_s[k as usize] - t).abs() < 0.5 / fps)
                .map_or(f64::NAN, |m| v - m)
        })
        .collect();
    Trace {
        t_s: recorded.t_s.clone(),
        value_mm,
    }
}

/// `trace` less its median over the last fifth of its finite samples (the
/// settled level), for comparing P1 tracks whose offsets differ (where
/// the camera axis meets the eye).
pub fn relative_to_settled(trace: &Trace) -> Trace {
    let finite: Vec<f64> = trace
        .value_mm
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let tail = &finite[finite.len() - finite.len() / 5..];
    let mut sorted = tail.to_vec();
    sorted.sort_by(f64::total_cmp);
    let level = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    Trace {
        t_s: trace.t_s.clone(),
        value_mm: trace.value_mm.iter().map(|v| v - level).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_residual_meets_samples_on_the_same_clock() {
        let rec = Trace {
            t_s: vec![0.0, 0.01, 0.02],
            value_mm: vec![1.0, f64::NAN, 3.0],
        };
        let model = Trace {
            t_s: vec![0.0, 0.01, 0.02, 0.03],
            value_mm: vec![0.5, 0.5, 0.5, 0.5],
        };
        let r = residual(&rec, &model, 100.0);
        assert_eq!(r.value_mm[0], 0.5);
        assert!(r.value_mm[1].is_nan());
        assert_eq!(r.value_mm[2], 2.5);
    }

    #[test]
    fn the_settled_level_is_taken_out() {
        let t = Trace {
            t_s: (0..10).map(|k| k as f64).collect(),
            value_mm: vec![5.0, 4.0, 3.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0],
        };
        let r = relative_to_settled(&t);
        assert_eq!(r.value_mm[0], 3.0);
        assert_eq!(r.value_mm[9], 0.0);
        let empty = relative_to_settled(&Trace {
            t_s: vec![],
            value_mm: vec![],
        });
        assert!(empty.value_mm.is_empty());
    }
}
