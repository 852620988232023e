//! Whole-recording analysis: stream frames from a [`FrameSource`] through
//! the ordered parallel pipeline ([`super::pipeline`]) and return one
//! [`FrameDetection`] per frame, in frame order. Memory: one decoded frame
//! per worker, whatever the recording length. The significant bit depth of
//! 16-bit recordings that do not state it is inferred once, from a few
//! frames ([`super::depth`]), before the run.
//!
//! A truncated recording (an MRAW file shorter than its header says) is
//! analysed up to the cut: [`analyze_recording`] returns the detections of
//! the complete frames before it and [`AnalysisEnd::Truncated`] with the
//! frame and its byte range; [`analyze_source`] gives the same rows with
//! the truncated frame as a last read-error row naming frame and bytes.

use super::depth::recording_depth;
use super::detect::{DetectParams, FrameDetection, detect_frame};
use super::pipeline::detect_range;
pub use super::pipeline::{Analysis, AnalysisEnd, Truncation};
use super::source::FrameSource;
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;

/// Options of a recording analysis.
#[derive(Clone, Debug)]
pub struct AnalyzeOptions {
    pub params: DetectParams,
    /// Progress is reported every `batch_frames` frames (and at the end).
    /// Default 32. (Frames are no longer decoded in batches: each worker
    /// holds one.)
    pub batch_frames: usize,
    /// Threads that read and detect (0 = one per core,
    /// [`default_workers`]). Default 0.
    pub workers: usize,
    /// Keep every frame's spot list (for overlays). Default false.
    pub keep_spots: bool,
    /// Analyse frames `first..end` only (end exclusive; `None` = to the end).
    pub first_frame: usize,
    pub end_frame: Option<usize>,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            params: DetectParams::default(),
            batch_frames: 32,
            workers: 0,
            keep_spots: false,
            first_frame: 0,
            end_frame: None,
        }
    }
}

/// Analyse a recording, as rows ([`analyze_recording`], then
/// [`Analysis::into_rows`]: a truncation is the last row, a read error
/// naming the frame and bytes).
pub fn analyze_source(
    source: &mut dyn FrameSource,
    opts: &AnalyzeOptions,
    progress: &mut dyn FnMut(usize, usize),
    cancel: Option<&AtomicBool>,
) -> Vec<FrameDetection> {
    analyze_recording(source, opts, progress, cancel).into_rows()
}

/// Analyse a recording. `progress(done, total)` is called on this thread
/// every `batch_frames` frames; setting `cancel` stops once the frames being
/// detected are done (the frames done so far, always `first_frame..k`, are
/// returned); a truncated file stops at the first frame not wholly in it.
/// The result does not depend on `workers` or thread timing.
pub fn analyze_recording(
    source: &mut dyn FrameSource,
    opts: &AnalyzeOptions,
    progress: &mut dyn FnMut(usize, usize),
    cancel: Option<&AtomicBool>,
) -> Analysis {
    let n = opts
        .end_frame
        .unwrap_or(source.frame_count())
        .min(source.frame_count());
    let first = opts.first_frame.min(n);
    let workers = match opts.workers {
        0 => default_workers(),
        w => w,
    };
    // One sample layout for every frame (stated, or inferred once from a
    // few frames), so that the thresholds do not vary from frame to frame.
    let mut params = opts.params.clone();
    if params.spots.sample_layout.is_none() {
        params.spots.sample_layout = Some(recording_depth(source).layout);
    }
    let detect = |f: &super::Frame| detect_frame(f, &params, opts.keep_spots);
    detect_range(
        source,
        first..n,
        workers,
        opts.batch_frames,
        &detect,
        progress,
        cancel,
    )
}

/// Detect in frames already in memory, in parallel.
pub fn detect_frames(frames: &[super::Frame], params: &DetectParams) -> Vec<FrameDetection> {
    frames
        .par_iter()
        .map(|f| detect_frame(f, params, false))
        .collect()
}

/// Worker threads used by the parallel detection (rayon's pool).
pub fn thread_count() -> usize {
    rayon::current_num_threads()
}

/// Workers of [`analyze_source`] by default: one per core the process may
/// use (1 if unknown).
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
