//! A fit target of named overshoot features with their σ — e.g. the
//! study's Table 2 — and its file, `features.json`:
//!
//! ```json
//! { "source": "Table 2 of the study (experiment)",
//!   "sign_convention": "study",
//!   "features": [
//!     { "name": "Y_peak",    "value": -0.2621, "sigma": 0.0026, "unit": "mm" },
//!     { "name": "t_half",    "value": 0.0158,  "sigma": 0.00045, "unit": "s" },
//!     { "name": "t_quarter", "value": 0.0252,  "sigma": 0.00045, "unit": "s" } ] }
//! ```
//!
//! Names and units are those of `signal::Features` (`Y_peak` mm, `t_half`,
//! `t_quarter`, `settling` s, `ringing_f` Hz, `ringing_zeta` 1); a unit
//! other than the name's is refused, not converted. `sign_convention`
//! says whose sign `Y_peak` has: `"overshoot"` (this project's Δx, which
//! grows with a lens decentred along the eye's +x; docs/optics.md) or
//! `"study"` (the study's P4 − P1, whose eq. 4 has the opposite slope in
//! decentration: its negative Y_peak is a positive one here).

use serde::Deserialize;

use crate::signal::Features;
use crate::study::porcine::PAPER_TABLE2_EXPERIMENT;

/// One overshoot feature a fit can target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum FeatureName {
    YPeak,
    THalf,
    TQuarter,
    Settling,
    RingingF,
    RingingZeta,
}

impl FeatureName {
    pub const ALL: [FeatureName; 6] = [
        FeatureName::YPeak,
        FeatureName::THalf,
        FeatureName::TQuarter,
        FeatureName::Settling,
        FeatureName::RingingF,
        FeatureName::RingingZeta,
    ];

    /// The name in files and reports.
    pub fn label(self) -> &'static str {
        match self {
            FeatureName::YPeak => "Y_peak",
            FeatureName::THalf => "t_half",
            FeatureName::TQuarter => "t_quarter",
            FeatureName::Settling => "settling",
            FeatureName::RingingF => "ringing_f",
            FeatureName::RingingZeta => "ringing_zeta",
        }
    }

    /// Its unit (values are in this unit, not SI, except the times).
    pub fn unit(self) -> &'static str {
        match self {
            FeatureName::YPeak => "mm",
            FeatureName::THalf | FeatureName::TQuarter | FeatureName::Settling => "s",
            FeatureName::RingingF => "Hz",
            FeatureName::RingingZeta => "1",
        }
    }

    pub fn parse(label: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.label() == label)
    }

    /// Its value in `f` (this project's sign), `None` when the trace has
    /// none (no half-depth crossing, no ringing, …).
    pub fn of(self, f: &Features) -> Option<f64> {
        match self {
            FeatureName::YPeak => Some(f.y_peak_mm),
            FeatureName::THalf => f.t_half_s,
            FeatureName::TQuarter => f.t_quarter_s,
            FeatureName::Settling => f.settling_time_s,
            FeatureName::RingingF => f.ringing.as_ref().map(|r| r.freq_hz),
            FeatureName::RingingZeta => f.ringing.as_ref().map(|r| r.damping_ratio),
        }
    }
}

/// Whose sign `Y_peak` has (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SignConvention {
    Overshoot,
    Study,
}

impl SignConvention {
    /// The factor from this project's Δx to the convention's.
    pub fn factor(self) -> f64 {
        match self {
            SignConvention::Overshoot => 1.0,
            SignConvention::Study => -1.0,
        }
    }
}

/// One targeted feature.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TargetFeature {
    pub name: FeatureName,
    /// In the feature's unit and the target's sign convention.
    pub value: f64,
    pub sigma: f64,
}

/// Named features with σ.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FeatureTarget {
    pub source: String,
    pub sign: SignConvention,
    pub features: Vec<TargetFeature>,
}

/// Why a features file was refused.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum FeatureTargetError {
    #[error("features file: {0}")]
    Json(String),
    #[error("features[{index}]: unknown feature '{name}' (known: {known})")]
    UnknownName {
        index: usize,
        name: String,
        known: String,
    },
    #[error("features[{index}] ({name}): unit '{unit}' — this feature is in '{expected}'")]
    WrongUnit {
        index: usize,
        name: String,
        unit: String,
        expected: &'static str,
    },
    #[error("features[{index}] ({name}): value {value} and σ {sigma} must be finite, σ > 0")]
    BadNumber {
        index: usize,
        name: String,
        value: f64,
        sigma: f64,
    },
    #[error("features[{index}] ({name}) is listed twice")]
    Repeated { index: usize, name: String },
    #[error(
        "sign_convention '{0}': use \"study\" (the study's P4 − P1) or \"overshoot\" (this project's Δx)"
    )]
    BadSign(String),
    #[error("the features file lists no feature")]
    Empty,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileFeature {
    name: String,
    value: f64,
    sigma: f64,
    unit: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    source: String,
    sign_convention: String,
    features: Vec<FileFeature>,
}

impl FeatureTarget {
    /// Reads a `features.json` text (see the module doc).
    pub fn parse(text: &str) -> Result<Self, FeatureTargetError> {
        let file: File =
            serde_json::from_str(text).map_err(|e| FeatureTargetError::Json(e.to_string()))?;
        let sign = match file.sign_convention.as_str() {
            "study" => SignConvention::Study,
            "overshoot" => SignConvention::Overshoot,
            other => return Err(FeatureTargetError::BadSign(other.into())),
        };
        let mut features: Vec<TargetFeature> = Vec::new();
        for (index, f) in file.features.into_iter().enumerate() {
            let name =
                FeatureName::parse(&f.name).ok_or_else(|| FeatureTargetError::UnknownName {
                    index,
                    name: f.name.clone(),
                    known: FeatureName::ALL.map(FeatureName::label).join(", "),
                })?;
            if f.unit != name.unit() {
                return Err(FeatureTargetError::WrongUnit {
                    index,
                    name: f.name,
                    unit: f.unit,
                    expected: name.unit(),
                });
            }
            if !(f.value.is_finite() && f.sigma.is_finite() && f.sigma > 0.0) {
                return Err(FeatureTargetError::BadNumber {
                    index,
                    name: f.name,
                    value: f.value,
                    sigma: f.sigma,
                });
            }
            if features.iter().any(|g| g.name == name) {
                return Err(FeatureTargetError::Repeated {
                    index,
                    name: f.name,
                });
            }
            features.push(TargetFeature {
                name,
                value: f.value,
                sigma: f.sigma,
            });
        }
        if features.is_empty() {
            return Err(FeatureTargetError::Empty);
        }
        Ok(Self {
            source: file.source,
            sign,
            features,
        })
    }

    /// The study's Table 2 (experiment: Y_peak, t½, t¼) in its own sign,
    /// with the σ this project assumes (the study gives none): 1 % of
    /// |Y_peak|, and for the widths a frame interval over √12 at 640 fps
    /// (0.45 ms: the spread of a crossing time read from frames).
    pub fn study_table2() -> Self {
        let (y, th, tq) = PAPER_TABLE2_EXPERIMENT;
        let frame_sigma_s = 1.0 / 640.0 / 12f64.sqrt();
        Self {
            source: "Table 2 of the study (experiment); σ assumed (1 % of Y_peak, 1 frame/√12)"
                .into(),
            sign: SignConvention::Study,
            features: vec![
                TargetFeature {
                    name: FeatureName::YPeak,
                    value: y,
                    sigma: 0.01 * y.abs(),
                },
                TargetFeature {
                    name: FeatureName::THalf,
                    value: th,
                    sigma: frame_sigma_s,
                },
                TargetFeature {
                    name: FeatureName::TQuarter,
                    value: tq,
                    sigma: frame_sigma_s,
                },
            ],
        }
    }

    /// The values in this project's sign (Y_peak flipped for the study's).
    pub fn values_in_overshoot_sign(&self) -> Vec<f64> {
        self.features
            .iter()
            .map(|f| {
                if f.name == FeatureName::YPeak {
                    f.value * self.sign.factor()
                } else {
                    f.value
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE2: &str = r#"{ "source": "Table 2", "sign_convention": "study", "features": [
        { "name": "Y_peak", "value": -0.2621, "sigma": 0.0026, "unit": "mm" },
        { "name": "t_half", "value": 0.0158, "sigma": 0.00045, "unit": "s" },
        { "name": "t_quarter", "value": 0.0252, "sigma": 0.00045, "unit": "s" } ] }"#;

    #[test]
    fn the_table2_file_reads_and_flips_y_peak_into_this_projects_sign() {
        let t = FeatureTarget::parse(TABLE2).unwrap();
        assert_eq!(t.sign, SignConvention::Study);
        assert_eq!(t.features.len(), 3);
        assert_eq!(t.values_in_overshoot_sign(), vec![0.2621, 0.0158, 0.0252]);
        // the built-in Table 2 has the same values
        let built_in = FeatureTarget::study_table2();
        let v: Vec<f64> = built_in.features.iter().map(|f| f.value).collect();
        assert_eq!(v, vec![-0.2621, 0.0158, 0.0252]);
    }

    #[test]
    fn bad_files_are_refused_naming_the_entry() {
        let cases = [
            (
                TABLE2.replace("\"t_half\"", "\"t_halve\""),
                "unknown feature 't_halve'",
            ),
            (
                TABLE2.replace("\"unit\": \"s\"", "\"unit\": \"ms\""),
                "unit 'ms'",
            ),
            (TABLE2.replace("0.0026", "0"), "σ 0"),
            (
                TABLE2.replace("\"study\"", "\"camera\""),
                "sign_convention 'camera'",
            ),
            (
                TABLE2.replace("\"t_quarter\"", "\"t_half\""),
                "listed twice",
            ),
            (
                TABLE2.replace("\"sigma\": 0.0026,", ""),
                "missing field `sigma`",
            ),
            (TABLE2.replace("\"source\"", "\"sauce\""), "unknown field"),
            (
                r#"{"sign_convention": "study", "features": []}"#.to_string(),
                "no feature",
            ),
        ];
        for (text, expected) in cases {
            let e = FeatureTarget::parse(&text).unwrap_err().to_string();
            assert!(e.contains(expected), "{e} (wanted '{expected}')");
        }
    }
}
