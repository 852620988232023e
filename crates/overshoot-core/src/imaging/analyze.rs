//! Whole-recording analysis: stream frames from a [`FrameSource`] in bounded
//! batches, detect in parallel (rayon), return one [`FrameDetection`] per
//! frame. Memory: `batch_frames` decoded frames at a time.

use super::detect::{DetectParams, FrameDetection, detect_frame};
use super::source::FrameSource;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Options of a recording analysis.
#[derive(Clone, Debug)]
pub struct AnalyzeOptions {
    pub params: DetectParams,
    /// Frames decoded per batch. Default 32 (≈42 MB of 8-bit 1280×1024).
    pub batch_frames: usize,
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
            keep_spots: false,
            first_frame: 0,
            end_frame: None,
        }
    }
}

/// Analyse a recording. `progress(done, total)` is called after each batch;
/// setting `cancel` stops after the current batch (the frames done so far
/// are returned).
pub fn analyze_source(
    source: &mut dyn FrameSource,
    opts: &AnalyzeOptions,
    progress: &mut dyn FnMut(usize, usize),
    cancel: Option<&AtomicBool>,
) -> Vec<FrameDetection> {
    let n = opts
        .end_frame
        .unwrap_or(source.frame_count())
        .min(source.frame_count());
    let first = opts.first_frame.min(n);
    let total = n - first;
    let batch = opts.batch_frames.max(1);
    let mut out = Vec::with_capacity(total);
    let mut i = first;
    while i < n {
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            break;
        }
        let end = (i + batch).min(n);
        let frames: Vec<_> = (i..end).map(|k| (k, source.read_frame(k))).collect();
        let mut dets: Vec<FrameDetection> = frames
            .into_par_iter()
            .map(|(k, r)| match r {
                Ok(f) => detect_frame(&f, &opts.params, opts.keep_spots),
                Err(e) => FrameDetection::read_error(k, e.to_string()),
            })
            .collect();
        out.append(&mut dets);
        i = end;
        progress(i - first, total);
    }
    out
}

/// Detect in frames already in memory, in parallel.
pub fn detect_frames(frames: &[super::Frame], params: &DetectParams) -> Vec<FrameDetection> {
    frames
        .par_iter()
        .map(|f| detect_frame(f, params, false))
        .collect()
}

/// Worker threads used by the parallel detection.
pub fn thread_count() -> usize {
    rayon::current_num_threads()
}
