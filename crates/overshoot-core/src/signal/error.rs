//! Typed errors of the signal stage.

use thiserror::Error;

/// Errors of trace analysis.
#[derive(Debug, Error, PartialEq)]
pub enum SignalError {
    /// Input arrays of different lengths.
    #[error("`{what}`: {a} values against {b}")]
    LengthMismatch {
        what: &'static str,
        a: usize,
        b: usize,
    },
    /// Too few usable samples.
    #[error("{what}: {have} usable samples, need at least {need}")]
    TooFewSamples {
        what: &'static str,
        have: usize,
        need: usize,
    },
    /// Times not strictly increasing.
    #[error("time is not increasing at sample {index}")]
    NonMonotonicTime { index: usize },
    /// A parameter is outside its range.
    #[error("parameter `{field}`: {message}")]
    InvalidParameter {
        field: &'static str,
        message: String,
    },
    /// The analysis found nothing to measure.
    #[error("{0}")]
    NotFound(String),
    /// A stage-log file could not be read.
    #[error("{path}{}: {message}", .line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Log {
        path: String,
        line: Option<usize>,
        message: String,
    },
}

/// Result alias of the signal stage.
pub type Result<T> = std::result::Result<T, SignalError>;
