//! Ordered parallel detection over a recording, streamed.
//!
//! `workers` threads each own a reader of the source and one reused frame
//! buffer. Worker 0 reads through the source itself; the others through
//! [`FrameSource::parallel_reader`] (an MRAW reader sharing the file handle,
//! a folder or TIFF reader of its own), or, for sources that cannot give one,
//! they take turns on the source behind a lock. Each worker claims the next
//! frame index from a shared counter, decodes it into its buffer
//! ([`FrameSource::read_frame_into`]: no per-frame allocation for MRAW),
//! detects, and sends the result to the calling thread, which puts the
//! results back in frame order and reports progress.
//!
//! - Memory: one decoded frame per worker (plus a packed-byte buffer per
//!   12/16-bit MRAW reader), whatever the recording length; the results held
//!   out of order are small (no pixels).
//! - Determinism: a frame's detection depends on its pixels alone and every
//!   reader decodes a frame identically, so the output does not depend on the
//!   thread timing (tested against the one-worker path).
//! - Cancel: workers stop claiming frames once the flag is set; claimed
//!   frames finish, so the output is always the contiguous prefix of the
//!   range.
//! - Errors: a frame that cannot be read gives
//!   [`FrameDetection::read_error`] with the reader's message (frame index,
//!   byte range); the other frames are unaffected. A truncated recording
//!   ([`ImagingError::TruncatedFrame`]: the file ends inside frame `k`, so
//!   every later frame is missing too) ends the range at `k`: workers stop
//!   claiming frames past it, the output is the frames before `k` and the
//!   end is [`AnalysisEnd::Truncated`] with the frame and bytes, whatever the
//!   worker count.

use super::detect::FrameDetection;
use super::error::ImagingError;
use super::frame::Frame;
use super::source::FrameSource;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, mpsc};

/// Why a range of frames ended.
#[derive(Clone, Debug, PartialEq)]
pub enum AnalysisEnd {
    /// Every frame of the range was read (each detected or a read error).
    Complete,
    /// The cancel flag stopped it; the output is the frames done.
    Cancelled,
    /// The recording ends inside a frame: the output is the frames before it.
    Truncated(Truncation),
}

/// Where a truncated recording ends (from [`ImagingError::TruncatedFrame`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Truncation {
    pub path: PathBuf,
    /// The first frame that is not wholly in the file.
    pub frame: usize,
    /// Its byte range `offset..end` in the file.
    pub offset: u64,
    pub end: u64,
    /// Bytes the file has.
    pub file_len: u64,
}

impl Truncation {
    /// The reader's error, as a message (file, frame, bytes).
    pub fn message(&self) -> String {
        ImagingError::TruncatedFrame {
            path: self.path.clone(),
            frame: self.frame,
            offset: self.offset,
            end: self.end,
            file_len: self.file_len,
        }
        .to_string()
    }
}

/// The frames of a range read, in frame order, and why the range ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// Frames `first..first + detections.len()` of the range.
    pub detections: Vec<FrameDetection>,
    pub end: AnalysisEnd,
}

impl Analysis {
    /// What to tell the user when the recording is truncated: the reader's
    /// message and how many frames before the cut were analysed.
    pub fn truncation_note(&self) -> Option<String> {
        match &self.end {
            AnalysisEnd::Truncated(t) => Some(format!(
                "{}; the {} complete frames before it were analysed, none after",
                t.message(),
                self.detections.len()
            )),
            _ => None,
        }
    }

    /// The rows as one list: a truncation becomes a last
    /// [`FrameDetection::read_error`] row for the truncated frame, with the
    /// reader's message (file, frame, bytes).
    pub fn into_rows(self) -> Vec<FrameDetection> {
        let mut rows = self.detections;
        if let AnalysisEnd::Truncated(t) = &self.end {
            rows.push(FrameDetection::read_error(t.frame, t.message()));
        }
        rows
    }
}

/// What a worker sends for one frame.
// Sent once per frame, moved into the output: boxing the row would cost an
// allocation per frame for no gain.
#[allow(clippy::large_enum_variant)]
enum Outcome {
    Row(FrameDetection),
    Truncated(Truncation),
}

/// How a worker gets its frames.
enum Reader<'a, 's> {
    /// A reader of its own.
    Own(Box<dyn FrameSource>),
    /// Turns on the caller's source.
    Shared(&'a Mutex<&'s mut dyn FrameSource>),
}

impl Reader<'_, '_> {
    fn read_into(&mut self, i: usize, frame: &mut Frame) -> super::Result<()> {
        match self {
            Reader::Own(r) => r.read_frame_into(i, frame),
            Reader::Shared(m) => {
                // A poisoned lock means another worker panicked; the scope
                // re-raises that panic, so carrying on here is harmless.
                let mut g = m.lock().unwrap_or_else(|e| e.into_inner());
                g.read_frame_into(i, frame)
            }
        }
    }
}

/// Read and detect frames `range` of `source` on `workers` threads (≥ 1);
/// results in frame order, up to the end of the range, a cancel or a
/// truncation. `progress(done, total)` runs on the calling thread every
/// `progress_every` frames and at the end; `cancel` is polled before each
/// frame is claimed.
pub fn detect_range(
    source: &mut dyn FrameSource,
    range: Range<usize>,
    workers: usize,
    progress_every: usize,
    detect: &(dyn Fn(&Frame) -> FrameDetection + Sync),
    progress: &mut dyn FnMut(usize, usize),
    cancel: Option<&AtomicBool>,
) -> Analysis {
    let (first, end) = (range.start, range.end.max(range.start));
    let total = end - first;
    // Rows are small (no pixels); reserve for a bounded prefix only, so
    // that a header announcing billions of frames reserves nothing huge.
    let mut out = Vec::with_capacity(total.min(1 << 16));
    if total == 0 {
        progress(0, 0);
        return Analysis {
            detections: out,
            end: AnalysisEnd::Complete,
        };
    }
    let workers = workers.clamp(1, total);
    let progress_every = progress_every.max(1);
    let own: Vec<Option<Box<dyn FrameSource>>> =
        (1..workers).map(|_| source.parallel_reader()).collect();
    let shared = Mutex::new(source);
    let next = AtomicUsize::new(first);
    // The first truncated frame seen: no frame at or past it is claimed.
    let stop_at = AtomicUsize::new(end);
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let mut truncation = None;
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
        let readers = std::iter::once(None).chain(own).map(|r| match r {
            Some(r) => Reader::Own(r),
            None => Reader::Shared(&shared),
        });
        for mut reader in readers {
            let (tx, next, stop_at, cancelled) = (tx.clone(), &next, &stop_at, &cancelled);
            s.spawn(move || {
                let mut frame = Frame::empty();
                while !cancelled() {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= stop_at.load(Ordering::Relaxed) {
                        break;
                    }
                    let outcome = match reader.read_into(k, &mut frame) {
                        Ok(()) => Outcome::Row(detect(&frame)),
                        Err(ImagingError::TruncatedFrame {
                            path,
                            frame,
                            offset,
                            end,
                            file_len,
                        }) => {
                            stop_at.fetch_min(k, Ordering::Relaxed);
                            Outcome::Truncated(Truncation {
                                path,
                                frame,
                                offset,
                                end,
                                file_len,
                            })
                        }
                        Err(e) => Outcome::Row(FrameDetection::read_error(k, e.to_string())),
                    };
                    if tx.send((k, outcome)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut pending = BTreeMap::new();
        let mut reported = None;
        for (k, outcome) in rx {
            if truncation.is_some() {
                continue; // frames past the cut, read before it was known
            }
            pending.insert(k, outcome);
            let before = out.len();
            while let Some(o) = pending.remove(&(first + out.len())) {
                match o {
                    Outcome::Row(d) => out.push(d),
                    Outcome::Truncated(t) => {
                        truncation = Some(t);
                        pending.clear();
                        break;
                    }
                }
            }
            let done = out.len();
            if done / progress_every > before / progress_every || done == total {
                progress(done, total);
                reported = Some(done);
            }
        }
        // Only claimed frames were sent, and claims run in index order, so
        // nothing stays pending.
        debug_assert!(pending.is_empty());
        if reported != Some(out.len()) {
            progress(out.len(), total);
        }
    });
    let end = match truncation {
        Some(t) => AnalysisEnd::Truncated(t),
        None if out.len() < total => AnalysisEnd::Cancelled,
        None => AnalysisEnd::Complete,
    };
    Analysis {
        detections: out,
        end,
    }
}
