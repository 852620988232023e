//! Why a parametric eye cannot be built.

use thiserror::Error;

/// A geometry that cannot be built from the scene values.
///
/// `field` is the dotted scene path of the value to change (e.g.
/// `geometry.zonule_span`), `reason` says what is wrong in words and numbers.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("{field}: {reason}")]
pub struct GeometryError {
    pub field: String,
    pub reason: String,
}

impl GeometryError {
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Shorthand for the millimetre figures in messages.
pub(crate) fn mm(value_m: f64) -> String {
    format!("{:.3} mm", value_m * 1e3)
}
