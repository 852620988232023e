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
//!   byte range); the other frames are unaffected.

use super::detect::FrameDetection;
use super::frame::Frame;
use super::source::FrameSource;
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, mpsc};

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
/// results in frame order. `progress(done, total)` runs on the calling
/// thread every `progress_every` frames and at the end; `cancel` is polled
/// before each frame is claimed.
pub fn detect_range(
    source: &mut dyn FrameSource,
    range: Range<usize>,
    workers: usize,
    progress_every: usize,
    detect: &(dyn Fn(&Frame) -> FrameDetection + Sync),
    progress: &mut dyn FnMut(usize, usize),
    cancel: Option<&AtomicBool>,
) -> Vec<FrameDetection> {
    let (first, end) = (range.start, range.end.max(range.start));
    let total = end - first;
    let mut out = Vec::with_capacity(total);
    if total == 0 {
        progress(0, 0);
        return out;
    }
    let workers = workers.clamp(1, total);
    let progress_every = progress_every.max(1);
    let own: Vec<Option<Box<dyn FrameSource>>> =
        (1..workers).map(|_| source.parallel_reader()).collect();
    let shared = Mutex::new(source);
    let next = AtomicUsize::new(first);
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel::<(usize, FrameDetection)>();
        let readers = std::iter::once(None).chain(own).map(|r| match r {
            Some(r) => Reader::Own(r),
            None => Reader::Shared(&shared),
        });
        for mut reader in readers {
            let (tx, next, cancelled) = (tx.clone(), &next, &cancelled);
            s.spawn(move || {
                let mut frame = Frame::empty();
                while !cancelled() {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= end {
                        break;
                    }
                    let det = match reader.read_into(k, &mut frame) {
                        Ok(()) => detect(&frame),
                        Err(e) => FrameDetection::read_error(k, e.to_string()),
                    };
                    if tx.send((k, det)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut pending = BTreeMap::new();
        let mut reported = None;
        for (k, det) in rx {
            pending.insert(k, det);
            let before = out.len();
            while let Some(d) = pending.remove(&(first + out.len())) {
                out.push(d);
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
    out
}
