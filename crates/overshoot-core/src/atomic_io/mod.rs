//! # atomic_io: outputs written whole or not at all
//!
//! Long jobs (`fit`, `diagnose`, `bench diagnose`, `synth`) end by writing
//! their results; an interruption (Ctrl-C, `kill -9`, a full disk, a
//! crash) must not leave a half-written file or folder in place of an
//! earlier, good one, and a rerun into the same place must work.
//!
//! - Files ([`file`]): [`write_atomic`] writes a temporary file beside the
//!   target (`.NAME.tmp-PID-N`, same folder, so the same file system),
//!   flushes it to disk (`fsync`) and renames it over the target — a rename
//!   within a file system is atomic, so a reader sees the old file or the
//!   new one, never a part. [`write_all_atomic`] does it for a set of files
//!   (every temporary written and flushed first, then the renames), so an
//!   interruption while writing leaves every earlier file as it was.
//! - Folders ([`dir`]): [`StagedDir`] writes a new version of a folder into
//!   `DIR.partial` beside it and, once complete, swaps it in
//!   (`DIR` → `DIR.previous`, `DIR.partial` → `DIR`, `DIR.previous`
//!   removed). A leftover `DIR.partial` is an interrupted run's and is
//!   removed by the next run; a lone `DIR.previous` (interrupted between
//!   the two renames) is put back as `DIR`. A folder is only replaced if it
//!   is empty, marked as an earlier output of the same command
//!   (`.overshoot-output`), or holds nothing but the entries that command
//!   writes, so that `--out .` can never delete unrelated files.
//!
//! One run at a time per output: two runs into the same folder share its
//! `DIR.partial`.

pub mod dir;
pub mod file;

pub use dir::{MARKER_FILE, StagedDir};
pub use file::{write_all_atomic, write_atomic, write_atomic_with, write_named_set_atomic};

use std::path::PathBuf;
use thiserror::Error;

/// Why an atomic write did not happen (the target is then as it was).
#[derive(Debug, Error)]
pub enum AtomicError {
    /// The operating system refused a step.
    #[error("{path}: {action}: {cause}")]
    Io {
        path: PathBuf,
        /// What was being done (`writing`, `renaming into place`, ...).
        action: &'static str,
        /// Kept as a field, not as the source, so that the message is not
        /// repeated when an error chain is printed.
        cause: std::io::Error,
    },
    /// The output folder holds something else than an earlier output.
    #[error(
        "{path} exists and is not an earlier output of `{owner}` (it holds `{entry}`); give a new or empty folder"
    )]
    NotAnOutput {
        path: PathBuf,
        owner: String,
        entry: String,
    },
}

impl AtomicError {
    pub(crate) fn io(
        path: impl Into<PathBuf>,
        action: &'static str,
        cause: std::io::Error,
    ) -> Self {
        AtomicError::Io {
            path: path.into(),
            action,
            cause,
        }
    }
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, AtomicError>;
