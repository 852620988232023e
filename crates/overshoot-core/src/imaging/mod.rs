//! # imaging: high-speed video in, Purkinje positions out
//!
//! Owns video import (streamed, bounded memory), Purkinje spot detection,
//! ring grouping and circle fitting, and the per-frame P1/P4 result.
//!
//! Import: every format implements [`FrameSource`] (`metadata()`,
//! `frame_count()`, `read_frame(i)`), one frame decoded per call:
//! a folder of PNG/TIFF/BMP frames ([`folder`]), a multi-page TIFF
//! ([`tiff_stack`]), a Photron MRAW with CIH/CIHX header ([`mraw`]).
//!
//! Detection (per frame, no state between frames, so frames run in parallel):
//! [`spots`] (noise estimate, coarse 4×4 block-max pass with tiled background
//! — medians by counting in [`rank`] —, full-resolution level-subtracted and
//! Gaussian-windowed centroids in the candidate windows, a censored fit for
//! saturated spots in `saturated`) → [`rings`] (MSAC triplet search with a flux gate, LED
//! angle-grid check, P1/P4 labelling by brightness and arc orientation, joint
//! leave-one-out reassignment, members merged with a foreign spot left out
//! by their flux and size in `merged`) → [`deblend`] (members weakly merged
//! with a foreign spot, or with one close by, re-centred by a fit of a
//! template of the ring's clean members plus a Gaussian neighbour; the
//! rings refitted) → [`circle_fit`] (Taubin, then geometric
//! Levenberg–Marquardt with centre standard errors) → [`detect`] (Δx, σ_Δx,
//! confidence, or a [`Rejection`]). [`analyze`] streams a whole recording
//! through [`pipeline`]: one reader and one reused frame buffer per worker
//! thread, results put back in frame order; a truncated MRAW ends the
//! analysis at the frame the file ends in ([`AnalysisEnd::Truncated`]).
//! [`memory_check`] runs that streaming on a recording as long as a real
//! one. [`testrender`] draws frames with exact truth and [`accuracy`]
//! measures the detector on them.
//!
//! Levels follow the data, not the container ([`levels`], [`depth`]): the
//! clip level and the contrast threshold come from the significant bits —
//! stated by an MRAW header or a folder sidecar's `significant_bits`, else
//! inferred once per recording from a few frames — so 12-bit data in 16-bit
//! words analyse like 8-bit ones. [`diagnose`] says why most frames of a
//! recording were rejected and which parameter would help; [`crb`] bounds
//! Δx on test-renderer frames and [`conditions`] runs issue 17's condition
//! matrix (bit depth × container, noise, shape, saturation, clutter,
//! intermittent LED, motion blur, vignetting).
//!
//! Coordinates: pixel centres at integer (x, y), x to the right, y down, in
//! image pixels (`_px`); millimetres at the eye (`_mm`) through
//! [`Calibration::mm_per_px`].

pub mod accuracy;
pub mod analyze;
pub mod circle_fit;
pub mod conditions;
#[cfg(test)]
mod conditions_tests;
pub mod crb;
pub mod deblend;
pub mod depth;
#[cfg(test)]
mod depth_tests;
pub mod detect;
pub mod diagnose;
pub mod error;
pub mod folder;
pub mod frame;
pub mod levels;
pub mod memory_check;
mod merged;
pub mod metadata;
pub mod mraw;
pub mod pipeline;
#[cfg(test)]
mod pipeline_tests;
pub mod rank;
pub mod rings;
/// The seeded generator (at the crate root; kept here for old paths).
pub use crate::rng;
mod saturated;
pub mod source;
pub mod spots;
pub mod testrender;
pub mod tiff_stack;
pub mod traces;

pub use analyze::{
    Analysis, AnalysisEnd, AnalyzeOptions, Truncation, analyze_recording, analyze_source,
};
pub use detect::{DetectParams, FrameDetection, Rejection, detect_frame};
pub use error::{ImagingError, Result};
pub use frame::{Frame, Pixels};
pub use metadata::{Calibration, MetadataOverrides, VideoMetadata};
pub use source::{FrameSource, MemorySource, open_video};
pub use traces::RecordedTraces;
