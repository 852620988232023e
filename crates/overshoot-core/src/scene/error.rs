//! Scene errors: every message names the file, the line and the field.

use std::path::PathBuf;
use thiserror::Error;

/// Where a problem sits in a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file, or `<memory>` for text not read from disk.
    pub file: PathBuf,
    /// 1-based line, when it could be found.
    pub line: Option<usize>,
    /// Dotted field path, e.g. `geometry.lens_thickness`.
    pub field: String,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file.display(), self.field),
            None => write!(f, "{}: {}", self.file.display(), self.field),
        }
    }
}

/// Why a scene could not be loaded or saved.
#[derive(Debug, Error)]
pub enum SceneError {
    #[error("cannot read scene {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write scene {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, a missing key or a value of the wrong type or unit.
    #[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        file: PathBuf,
        line: Option<usize>,
        message: String,
    },
    #[error("{file}: unsupported scene format {found}; this version reads format = {supported}")]
    Format {
        file: PathBuf,
        found: i64,
        supported: i64,
    },
    /// A value outside its physical range.
    #[error("{location} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        location: Location,
        value: String,
        allowed: String,
    },
    /// Values that are each fine but cannot build together (e.g. lens wider than the globe).
    #[error("{location}: inconsistent geometry: {reason}")]
    Inconsistent { location: Location, reason: String },
    /// Several problems at once (all of them are reported, not only the first).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<SceneError>),
}
