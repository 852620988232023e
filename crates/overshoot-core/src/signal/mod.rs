//! # signal: P4 − P1 traces in, overshoot features out
//!
//! The same code serves measured traces (from `imaging`) and simulated ones.
//!
//! - [`trace`]: the time series (t [s], Δx [mm], NaN where a frame was
//!   rejected).
//! - [`align`]: the end of the rotation, t_stop, from a stage log (ω or θ
//!   versus t) or from the recording's own P1 track.
//! - [`smooth`]: a local-quadratic kernel smoother (gap tolerant).
//! - [`features`]: Y_peak, t½, t¼ (widths of the overshoot pattern at half
//!   and quarter depth, sub-frame interpolated), settling time.
//! - [`pencil`]: ringing frequency and damping ratio by the matrix pencil
//!   method.
//! - [`uncertainty`]: statistics over repeated recordings and a moving-block
//!   residual bootstrap.
//! - [`globe`]: the globe's angle from the P1 track, and the trace with the
//!   globe's share taken out.
//! - [`header_csv`]: CSV files with a header row (columns by name), the
//!   reader of recorded traces, pose histories and motions.

pub mod align;
pub mod error;
pub mod features;
pub mod globe;
pub mod header_csv;
pub mod pencil;
pub mod smooth;
pub mod trace;
pub mod uncertainty;

pub use error::{Result, SignalError};
pub use features::{Baseline, FeatureParams, Features, compute_features};
pub use header_csv::{CsvError, HeaderCsv};
pub use trace::Trace;
