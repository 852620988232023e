//! Typed errors of the imaging stage.
//!
//! Every variant names what failed and where: the file, the frame index and,
//! where the format has one, the byte offset. A failed frame never poisons the
//! source: frames before a truncation stay readable.

use std::path::PathBuf;
use thiserror::Error;

/// Errors of video import and Purkinje detection.
#[derive(Debug, Error)]
pub enum ImagingError {
    /// The operating system refused a read or write.
    #[error("{path}: i/o error: {cause}")]
    Io {
        path: PathBuf,
        /// Kept as a field, not as the error source, so that the message is
        /// not repeated when an error chain is printed.
        cause: std::io::Error,
    },
    /// The file ends inside (or before) a frame.
    #[error(
        "{path}: frame {frame} is truncated: it needs bytes {offset}..{end} but the file has {file_len} bytes"
    )]
    TruncatedFrame {
        path: PathBuf,
        frame: usize,
        offset: u64,
        end: u64,
        file_len: u64,
    },
    /// A frame's bytes are present but cannot be decoded.
    #[error("{path}: frame {frame}{}: cannot decode: {message}", offset_text(*.offset))]
    CorruptFrame {
        path: PathBuf,
        frame: usize,
        offset: Option<u64>,
        message: String,
    },
    /// A header (CIH, CIHX, sidecar) has a bad or missing entry.
    #[error("{path}{}: {message}", line_text(*.line))]
    Header {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// A frame differs in size or depth from the recording's first frame.
    #[error(
        "{path}: frame {frame} is {got_width_px}×{got_height_px} px, {got_bits}-bit, but the recording is {want_width_px}×{want_height_px} px, {want_bits}-bit"
    )]
    FrameMismatch {
        path: PathBuf,
        frame: usize,
        got_width_px: u32,
        got_height_px: u32,
        got_bits: u8,
        want_width_px: u32,
        want_height_px: u32,
        want_bits: u8,
    },
    /// The index asked for is not in the recording.
    #[error("frame {frame} is out of range: the recording has {count} frames")]
    FrameOutOfRange { frame: usize, count: usize },
    /// The file is valid but uses a feature this reader does not handle.
    #[error("{path}: unsupported: {what}")]
    Unsupported { path: PathBuf, what: String },
    /// A folder or file holds no frames.
    #[error("{path}: no frames found")]
    Empty { path: PathBuf },
    /// A parameter is outside its allowed range.
    #[error("parameter `{field}`: {message}")]
    InvalidParameter {
        field: &'static str,
        message: String,
    },
}

fn offset_text(offset: Option<u64>) -> String {
    offset
        .map(|o| format!(" (byte offset {o})"))
        .unwrap_or_default()
}

fn line_text(line: Option<usize>) -> String {
    line.map(|l| format!(" line {l}")).unwrap_or_default()
}

/// Result alias of the imaging stage.
pub type Result<T> = std::result::Result<T, ImagingError>;

impl ImagingError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ImagingError::Io {
            path: path.into(),
            cause: source,
        }
    }
}
