//! Whole-recording analysis: stream frames from a [`FrameSource`] in bounded
//! batches, detect in parallel (rayon), return one [`FrameDetection`] per
//! frame. Memory: two batches of `batch_frames` decoded frames (the next
//! batch is read while the current one is detected).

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
    let read = |src: &mut dyn FrameSource,
                a: usize,
                b: usize|
     -> Vec<(usize, super::Result<super::Frame>)> {
        (a..b).map(|k| (k, src.read_frame(k))).collect()
    };
    // Pipeline: batch k+1 is read while batch k is detected (2 batches in memory).
    let mut i = first;
    let mut current = read(source, i, (i + batch).min(n));
    while !current.is_empty() {
        let end = (i + current.len()).min(n);
        let stop = cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        let next_end = if stop { end } else { (end + batch).min(n) };
        let (next, mut dets) = rayon::join(
            || read(source, end, next_end),
            || {
                current
                    .into_par_iter()
                    .map(|(k, r)| match r {
                        Ok(f) => detect_frame(&f, &opts.params, opts.keep_spots),
                        Err(e) => FrameDetection::read_error(k, e.to_string()),
                    })
                    .collect::<Vec<_>>()
            },
        );
        out.append(&mut dets);
        i = end;
        progress(i - first, total);
        if stop {
            break;
        }
        current = next;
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
