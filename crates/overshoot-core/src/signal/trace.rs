//! A sampled trace: times [s] and values [mm]; NaN marks a missing sample
//! (a rejected frame). Times must be strictly increasing.

use super::error::{Result, SignalError};
use serde::{Deserialize, Serialize};

/// A P4 − P1 (or any) trace.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    pub t_s: Vec<f64>,
    /// Values [mm]; NaN where missing.
    pub value_mm: Vec<f64>,
}

impl Trace {
    /// A trace; checks lengths and increasing time.
    pub fn new(t_s: Vec<f64>, value_mm: Vec<f64>) -> Result<Self> {
        if t_s.len() != value_mm.len() {
            return Err(SignalError::LengthMismatch {
                what: "t_s vs value_mm",
                a: t_s.len(),
                b: value_mm.len(),
            });
        }
        for i in 1..t_s.len() {
            if t_s[i].is_nan() || t_s[i] <= t_s[i - 1] {
                return Err(SignalError::NonMonotonicTime { index: i });
            }
        }
        Ok(Trace { t_s, value_mm })
    }

    /// Uniformly sampled trace starting at `t0_s`.
    pub fn uniform(t0_s: f64, dt_s: f64, value_mm: Vec<f64>) -> Self {
        let t_s = (0..value_mm.len())
            .map(|i| t0_s + i as f64 * dt_s)
            .collect();
        Trace { t_s, value_mm }
    }

    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Number of finite samples.
    pub fn valid_count(&self) -> usize {
        self.value_mm.iter().filter(|v| v.is_finite()).count()
    }

    /// Median sample spacing [s].
    pub fn median_dt_s(&self) -> f64 {
        let mut d: Vec<f64> = self.t_s.windows(2).map(|w| w[1] - w[0]).collect();
        if d.is_empty() {
            return f64::NAN;
        }
        d.sort_by(|a, b| a.total_cmp(b));
        d[d.len() / 2]
    }

    /// The same samples with times shifted by −t_ref (t = 0 at t_ref).
    pub fn shifted(&self, t_ref_s: f64) -> Trace {
        Trace {
            t_s: self.t_s.iter().map(|t| t - t_ref_s).collect(),
            value_mm: self.value_mm.clone(),
        }
    }
}
