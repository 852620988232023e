//! What a fit is compared against: a weighted vector of data.
//!
//! A target holds `N` samples `y_i` with standard deviations `σ_i > 0`, and
//! optionally a time `t_i` (a trace) or a name (features: Y_peak, t½, ...).
//! The weighted residual of a model prediction `m_i` is
//!
//! ```text
//! r_i = (m_i − y_i) / σ_i,        χ² = Σ r_i²
//! ```
//!
//! Samples whose value is NaN (a frame the detector lost) are dropped when the
//! target is built and counted in [`Target::n_excluded`]; [`Target::source_index`]
//! maps each kept sample back to its position in the input. A finite value
//! with a σ that is not finite and positive is an error naming the sample.

use serde::Serialize;

/// Why a target could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TargetError {
    #[error("{what} has {found} entries, the values have {expected}")]
    LengthMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("sample {index} ({label}): σ = {sigma} must be finite and > 0")]
    BadSigma {
        index: usize,
        label: String,
        sigma: f64,
    },
    #[error("sample {index}: time {time_s} s is not finite")]
    BadTime { index: usize, time_s: f64 },
    #[error("no usable samples ({n_excluded} excluded as NaN{window})")]
    Empty { n_excluded: usize, window: String },
    #[error("window {t0_s}..{t1_s} s is empty or reversed")]
    BadWindow { t0_s: f64, t1_s: f64 },
}

/// Weighted data: values, σ, and times or names per sample.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Target {
    values: Vec<f64>,
    sigma: Vec<f64>,
    times_s: Option<Vec<f64>>,
    names: Option<Vec<String>>,
    source_index: Vec<usize>,
    n_excluded: usize,
}

impl Target {
    /// A trace: samples at `times_s` with values and σ per sample. NaN values are excluded.
    pub fn trace(times_s: &[f64], values: &[f64], sigma: &[f64]) -> Result<Self, TargetError> {
        if times_s.len() != values.len() {
            return Err(TargetError::LengthMismatch {
                what: "times",
                expected: values.len(),
                found: times_s.len(),
            });
        }
        if let Some((index, &time_s)) = times_s.iter().enumerate().find(|(_, t)| !t.is_finite()) {
            return Err(TargetError::BadTime { index, time_s });
        }
        Self::build(values, sigma, Some(times_s), None)
    }

    /// Named features with σ (e.g. `Y_peak`, `t_half`). NaN values are excluded.
    pub fn features(names: &[&str], values: &[f64], sigma: &[f64]) -> Result<Self, TargetError> {
        if names.len() != values.len() {
            return Err(TargetError::LengthMismatch {
                what: "names",
                expected: values.len(),
                found: names.len(),
            });
        }
        let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        Self::build(values, sigma, None, Some(&names))
    }

    fn build(
        values: &[f64],
        sigma: &[f64],
        times_s: Option<&[f64]>,
        names: Option<&[String]>,
    ) -> Result<Self, TargetError> {
        if sigma.len() != values.len() {
            return Err(TargetError::LengthMismatch {
                what: "sigma",
                expected: values.len(),
                found: sigma.len(),
            });
        }
        let mut target = Target {
            values: Vec::new(),
            sigma: Vec::new(),
            times_s: times_s.map(|_| Vec::new()),
            names: names.map(|_| Vec::new()),
            source_index: Vec::new(),
            n_excluded: 0,
        };
        for (index, (&y, &s)) in values.iter().zip(sigma).enumerate() {
            if y.is_nan() {
                target.n_excluded += 1;
                continue;
            }
            if !(s.is_finite() && s > 0.0) {
                let label = match (names, times_s) {
                    (Some(n), _) => n[index].clone(),
                    (_, Some(t)) => format!("t = {} s", t[index]),
                    _ => String::new(),
                };
                return Err(TargetError::BadSigma {
                    index,
                    label,
                    sigma: s,
                });
            }
            target.values.push(y);
            target.sigma.push(s);
            if let (Some(t), Some(out)) = (times_s, target.times_s.as_mut()) {
                out.push(t[index]);
            }
            if let (Some(n), Some(out)) = (names, target.names.as_mut()) {
                out.push(n[index].clone());
            }
            target.source_index.push(index);
        }
        if target.values.is_empty() {
            return Err(TargetError::Empty {
                n_excluded: target.n_excluded,
                window: String::new(),
            });
        }
        Ok(target)
    }

    /// The samples with `t0_s ≤ t ≤ t1_s` (a trace; a features target is returned whole).
    pub fn window(&self, t0_s: f64, t1_s: f64) -> Result<Self, TargetError> {
        if t0_s.is_nan() || t1_s.is_nan() || t0_s >= t1_s {
            return Err(TargetError::BadWindow { t0_s, t1_s });
        }
        let Some(times) = &self.times_s else {
            return Ok(self.clone());
        };
        let keep: Vec<usize> = (0..self.len())
            .filter(|&i| times[i] >= t0_s && times[i] <= t1_s)
            .collect();
        if keep.is_empty() {
            return Err(TargetError::Empty {
                n_excluded: self.n_excluded,
                window: format!(", none in {t0_s}..{t1_s} s"),
            });
        }
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
        Ok(Target {
            values: pick(&self.values),
            sigma: pick(&self.sigma),
            times_s: Some(pick(times)),
            names: None,
            source_index: keep.iter().map(|&i| self.source_index[i]).collect(),
            n_excluded: self.n_excluded,
        })
    }

    /// Both targets, one after the other (a trace and its features); the model
    /// predicts `self`'s samples then `other`'s. Times and names are kept only
    /// if both have them.
    pub fn concat(&self, other: &Target) -> Target {
        let join = |a: &[f64], b: &[f64]| [a, b].concat();
        Target {
            values: join(&self.values, &other.values),
            sigma: join(&self.sigma, &other.sigma),
            times_s: match (&self.times_s, &other.times_s) {
                (Some(a), Some(b)) => Some(join(a, b)),
                _ => None,
            },
            names: match (&self.names, &other.names) {
                (Some(a), Some(b)) => Some([a.clone(), b.clone()].concat()),
                _ => None,
            },
            source_index: self
                .source_index
                .iter()
                .copied()
                .chain(other.source_index.iter().copied())
                .collect(),
            n_excluded: self.n_excluded + other.n_excluded,
        }
    }

    /// Number of usable samples.
    pub fn len(&self) -> usize {
        self.values.len()
    }
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    pub fn sigma(&self) -> &[f64] {
        &self.sigma
    }
    /// Times of the usable samples (a trace), where the model must predict.
    pub fn times_s(&self) -> Option<&[f64]> {
        self.times_s.as_deref()
    }
    pub fn names(&self) -> Option<&[String]> {
        self.names.as_deref()
    }
    /// Position of each usable sample in the input it was built from.
    pub fn source_index(&self) -> &[usize] {
        &self.source_index
    }
    /// Samples dropped because their value was NaN.
    pub fn n_excluded(&self) -> usize {
        self.n_excluded
    }

    /// `r_i = (model_i − y_i)/σ_i` into `out`.
    pub fn residuals(&self, model: &[f64], out: &mut [f64]) {
        for (((r, m), y), s) in out.iter_mut().zip(model).zip(&self.values).zip(&self.sigma) {
            *r = (m - y) / s;
        }
    }

    /// Weighted total sum of squares about the weighted mean,
    /// `Σ ((y_i − ȳ_w)/σ_i)²` with `ȳ_w = Σ(y_i/σ_i²)/Σ(1/σ_i²)` (the R² denominator).
    pub fn weighted_total_ss(&self) -> f64 {
        let w: Vec<f64> = self.sigma.iter().map(|s| 1.0 / (s * s)).collect();
        let mean =
            self.values.iter().zip(&w).map(|(y, w)| y * w).sum::<f64>() / w.iter().sum::<f64>();
        self.values
            .iter()
            .zip(&w)
            .map(|(y, w)| (y - mean).powi(2) * w)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_samples_are_excluded_and_counted() {
        let t = Target::trace(
            &[0.0, 1.0, 2.0, 3.0],
            &[1.0, f64::NAN, 3.0, 4.0],
            &[0.1, f64::NAN, 0.2, 0.5],
        )
        .unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t.n_excluded(), 1);
        assert_eq!(t.times_s().unwrap(), &[0.0, 2.0, 3.0]);
        assert_eq!(t.source_index(), &[0, 2, 3]);
        let mut r = vec![0.0; 3];
        t.residuals(&[1.5, 3.0, 3.0], &mut r);
        assert_eq!(r, vec![5.0, 0.0, -2.0]);
        let w = t.window(1.5, 10.0).unwrap();
        assert_eq!(
            (w.values(), w.source_index()),
            (&[3.0, 4.0][..], &[2, 3][..])
        );
    }

    #[test]
    fn bad_inputs_are_errors_with_the_sample() {
        let e = Target::trace(&[0.0, 1.0], &[1.0, 2.0], &[0.1, 0.0]).unwrap_err();
        assert!(matches!(e, TargetError::BadSigma { index: 1, .. }), "{e}");
        let e = Target::features(&["Y_peak", "t_half"], &[1.0, 2.0], &[0.1, f64::INFINITY])
            .unwrap_err();
        assert!(e.to_string().contains("t_half"), "{e}");
        assert!(matches!(
            Target::trace(&[0.0], &[1.0, 2.0], &[1.0, 1.0]),
            Err(TargetError::LengthMismatch { what: "times", .. })
        ));
        assert!(matches!(
            Target::trace(&[0.0, 1.0], &[f64::NAN, f64::NAN], &[1.0, 1.0]),
            Err(TargetError::Empty { n_excluded: 2, .. })
        ));
        let t = Target::trace(&[0.0, 1.0], &[1.0, 2.0], &[1.0, 1.0]).unwrap();
        assert!(matches!(t.window(5.0, 6.0), Err(TargetError::Empty { .. })));
        assert!(matches!(
            t.window(1.0, 0.0),
            Err(TargetError::BadWindow { .. })
        ));
    }

    #[test]
    fn features_concat_and_weighted_ss() {
        let f = Target::features(&["a", "b"], &[1.0, 3.0], &[1.0, 1.0]).unwrap();
        assert_eq!(f.weighted_total_ss(), 2.0);
        let t = Target::trace(&[0.0], &[5.0], &[0.5]).unwrap();
        let both = t.concat(&f);
        assert_eq!(both.values(), &[5.0, 1.0, 3.0]);
        assert_eq!(both.sigma(), &[0.5, 1.0, 1.0]);
        assert!(both.times_s().is_none() && both.names().is_none());
    }
}
