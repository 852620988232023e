//! The recorded target read from `analyze-video`'s `trace.csv`: the
//! columns `t_from_stop_s` (rows without a stop time are dropped),
//! `dx_mm` (empty = rejected frame, NaN), `sigma_dx_mm` (empty = 1 mm,
//! i.e. unweighted) and, when present, `p1_x_mm` (the P1 track; older
//! files lack it). Errors name the file, line and column
//! ([`CsvError`]).

use super::scene_fit::RecordedTarget;
use crate::signal::{CsvError, HeaderCsv};

impl RecordedTarget {
    /// The target held by a trace CSV already read; `exposure_s` is the
    /// camera's exposure of one frame.
    pub fn from_trace_csv(csv: &HeaderCsv, exposure_s: f64) -> Result<Self, CsvError> {
        let tau = csv.column_or_nan("t_from_stop_s")?;
        if tau.iter().all(|t| t.is_nan()) {
            return Err(CsvError::EmptyColumn {
                source_name: csv.source_name().to_string(),
                name: "t_from_stop_s".into(),
                hint: "analyze-video found no stop; rerun analyze-video with --stage-log",
            });
        }
        let dx = csv.column_or_nan("dx_mm")?;
        let sigma = csv.column_or_nan("sigma_dx_mm")?;
        let keep: Vec<usize> = (0..tau.len()).filter(|&i| tau[i].is_finite()).collect();
        // the P1 track is optional
        let p1 = csv.column_or_nan("p1_x_mm").unwrap_or_default();
        Ok(RecordedTarget {
            p1_mm: if p1.is_empty() {
                Vec::new()
            } else {
                keep.iter().map(|&i| p1[i]).collect()
            },
            times_from_stop_s: keep.iter().map(|&i| tau[i]).collect(),
            dx_mm: keep.iter().map(|&i| dx[i]).collect(),
            sigma_mm: keep
                .iter()
                .map(|&i| if sigma[i].is_finite() { sigma[i] } else { 1.0 })
                .collect(),
            exposure_s,
            source: csv.source_name().to_string(),
        })
    }

    /// Parse trace CSV text; `source_name` names it in errors and reports.
    pub fn from_trace_csv_str(
        text: &str,
        source_name: &str,
        exposure_s: f64,
    ) -> Result<Self, CsvError> {
        RecordedTarget::from_trace_csv(&HeaderCsv::parse(text, source_name)?, exposure_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_without_a_stop_time_are_dropped_and_missing_sigma_is_one() {
        let text = "t_s,t_from_stop_s,dx_mm,sigma_dx_mm\n0,,0.1,0.01\n1,-0.5,,0.01\n2,0.5,0.2,\n";
        let t = RecordedTarget::from_trace_csv_str(text, "trace.csv", 1e-3).unwrap();
        assert_eq!(t.times_from_stop_s, vec![-0.5, 0.5]);
        assert!(t.dx_mm[0].is_nan() && t.dx_mm[1] == 0.2);
        assert_eq!(t.sigma_mm, vec![0.01, 1.0]);
        assert!(t.p1_mm.is_empty());
        let with_p1 = "t_from_stop_s,dx_mm,sigma_dx_mm,p1_x_mm\n-0.5,0.1,0.01,0.3\n0.5,0.2,0.01,\n";
        let t = RecordedTarget::from_trace_csv_str(with_p1, "trace.csv", 1e-3).unwrap();
        assert!(t.p1_mm[0] == 0.3 && t.p1_mm[1].is_nan());
        let none = "t_from_stop_s,dx_mm,sigma_dx_mm\n,1,1\n";
        let e = RecordedTarget::from_trace_csv_str(none, "trace.csv", 1e-3).unwrap_err();
        assert!(e.to_string().contains("--stage-log"), "{e}");
    }
}
