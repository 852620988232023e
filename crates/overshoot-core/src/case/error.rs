//! Case-file errors: every message starts with `file:line:` (the line of
//! the offending key, or of its table) and names the field.

use std::path::PathBuf;

/// Why a case file could not be loaded, built or run.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    // (fields are not named `source`: the message already carries the
    // cause, and a chained source would print it twice)
    #[error("cannot read case file {path}: {error}")]
    Read {
        path: PathBuf,
        error: std::io::Error,
    },
    /// TOML syntax, an unknown or missing key, a value of the wrong type or unit.
    #[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        file: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// A value that parses but does not make a problem (unknown tag, missing
    /// boundary condition, out of range, ...).
    #[error("{file}{}: {field}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        file: PathBuf,
        line: Option<usize>,
        field: String,
        message: String,
    },
    /// The solver stopped (diverged, cancelled, did not converge).
    #[error("{file}: {error}")]
    Solve {
        file: PathBuf,
        error: crate::fsi::FsiError,
    },
}
