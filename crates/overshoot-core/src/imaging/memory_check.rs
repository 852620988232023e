//! The bounded-memory check of a long recording (issue 18, deliverable 4):
//! streamed analysis of an MRAW file as long as a real one, against an
//! in-memory run, and its truncated copies refused with frame and byte.
//!
//! 1. **Write**: `distinct_frames` nominal frames are rendered
//!    ([`nominal_sequence_frame`]) and written over and over, frame by
//!    frame, by [`MrawWriter`] until the recording has `frames` frames
//!    (frame `i` holds the pixels of distinct frame `i mod distinct`).
//! 2. **Reference**: the distinct frames are analysed in memory
//!    ([`MemorySource`], the same workers and the sample layout the file
//!    states) — the short in-memory run of the recording's first frames.
//! 3. **Stream**: the file is analysed streamed ([`analyze_recording`]) with
//!    the rendered frames dropped; every row must equal the reference row of
//!    its distinct frame (all fields but the index), so the first
//!    `distinct_frames` rows are the in-memory trace exactly.
//! 4. **Cuts**: the file is truncated at `cuts` seeded random byte
//!    positions, longest first, *in place* (it is the check's own file:
//!    cutting it is cutting a copy, without copying gigabytes). Each cut is
//!    analysed from `frames_before_cut` frames before it (or from frame 0):
//!    the analysis must end with [`AnalysisEnd::Truncated`] naming the frame
//!    that contains the cut and its byte range, and keep every frame before
//!    it equal to the streamed run.
//!
//! `observer(phase, done, total)` is called at the start of each phase
//! (`done = 0`) and as it advances, so that a caller can read the memory
//! peak of each phase (`overshoot-cli bench video-memory` reads VmHWM).
//! Times are measured, never asserted.

use super::analyze::{Analysis, AnalysisEnd, AnalyzeOptions, analyze_recording};
use super::depth::recording_depth;
use super::detect::FrameDetection;
use super::error::{ImagingError, Result};
use super::frame::Frame;
use super::mraw::{HeaderKind, MrawSource, MrawWriter};
use super::source::MemorySource;
use super::testrender::nominal_sequence_frame;
use crate::rng::Rng;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the check writes and analyses.
#[derive(Clone, Debug)]
pub struct MemoryCheckSpec {
    /// Frames of the recording (issue 18: 10,000).
    pub frames: usize,
    /// Frame size (issue 18: 1280×1024; at least 240×200 for the rings).
    pub width_px: u32,
    pub height_px: u32,
    /// MRAW `Color Bit`: 8, 12 or 16 (issue 18: 12).
    pub color_bit: u8,
    /// Frames rendered and cycled; also the length of the in-memory run.
    pub distinct_frames: usize,
    /// Truncated copies checked.
    pub cuts: usize,
    /// Seed of the cut positions.
    pub seed: u64,
    /// Analysis workers (0 = one per core).
    pub workers: usize,
    /// Frames analysed before each cut (`None`: every frame from 0).
    pub frames_before_cut: Option<usize>,
}

/// The phases, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Write,
    Reference,
    Stream,
    /// The `k`-th cut (0-based).
    Cut(usize),
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Phase::Write => write!(f, "write"),
            Phase::Reference => write!(f, "in-memory reference"),
            Phase::Stream => write!(f, "streamed analysis"),
            Phase::Cut(k) => write!(f, "cut {}", k + 1),
        }
    }
}

/// One truncated copy and what its analysis said.
#[derive(Clone, Debug)]
pub struct CutCheck {
    /// The file was cut to this many bytes.
    pub file_len: u64,
    /// The frame the cut falls in (`file_len / frame_bytes`).
    pub want_frame: usize,
    /// The analysis started at this frame.
    pub from_frame: usize,
    /// How the analysis ended.
    pub end: AnalysisEnd,
    /// Rows analysed (frames `from_frame..from_frame + kept_frames`).
    pub kept_frames: usize,
    /// Those rows equal the streamed run's.
    pub kept_equal: bool,
    pub seconds: f64,
    frame_bytes: u64,
}

impl CutCheck {
    /// Refused at the right frame and bytes, with every earlier frame kept.
    pub fn passed(&self) -> bool {
        let at = self.want_frame as u64 * self.frame_bytes;
        let named = matches!(&self.end, AnalysisEnd::Truncated(t)
            if t.frame == self.want_frame && t.offset == at
                && t.end == at + self.frame_bytes && t.file_len == self.file_len);
        named && self.kept_equal && self.kept_frames == self.want_frame - self.from_frame
    }
}

/// What the check found.
#[derive(Clone, Debug)]
pub struct MemoryCheckReport {
    pub mraw_path: PathBuf,
    pub file_bytes: u64,
    pub frame_bytes: u64,
    pub frames: usize,
    pub distinct_frames: usize,
    /// Rows of the streamed analysis and how it ended.
    pub streamed_frames: usize,
    pub stream_end: AnalysisEnd,
    /// Frames with a Δx in the streamed analysis.
    pub accepted_frames: usize,
    /// Streamed rows that differ from their reference row, and the first.
    pub mismatches: usize,
    pub first_mismatch: Option<usize>,
    pub write_s: f64,
    pub reference_s: f64,
    pub stream_s: f64,
    pub cuts: Vec<CutCheck>,
}

impl MemoryCheckReport {
    /// Every frame streamed, equal to the in-memory run, every cut passed.
    pub fn passed(&self) -> bool {
        self.stream_end == AnalysisEnd::Complete
            && self.streamed_frames == self.frames
            && self.mismatches == 0
            && self.cuts.iter().all(CutCheck::passed)
    }
}

/// Run the check in `dir` (the recording is `dir/long.mraw` + `.cih`; the
/// caller removes `dir`).
pub fn run_memory_check(
    spec: &MemoryCheckSpec,
    dir: &Path,
    observer: &mut dyn FnMut(Phase, usize, usize),
) -> Result<MemoryCheckReport> {
    validate(spec)?;
    let (n, d) = (spec.frames, spec.distinct_frames);
    observer(Phase::Write, 0, n);
    let t = Instant::now();
    let distinct: Vec<Frame> = (0..d)
        .map(|i| nominal_sequence_frame(i, spec.width_px, spec.height_px, spec.color_bit))
        .collect();
    let stem = dir.join("long");
    let mut w = MrawWriter::create(
        &stem,
        spec.width_px,
        spec.height_px,
        spec.color_bit,
        640.0,
        HeaderKind::Cih,
    )?;
    for i in 0..n {
        w.write_frame(&distinct[i % d])?;
        if (i + 1) % 256 == 0 {
            observer(Phase::Write, i + 1, n);
        }
    }
    let (mraw_path, header_path) = w.finish()?;
    let write_s = t.elapsed().as_secs_f64();

    observer(Phase::Reference, 0, d);
    let t = Instant::now();
    let mut opts = AnalyzeOptions {
        workers: spec.workers,
        ..AnalyzeOptions::default()
    };
    let mut file = MrawSource::open(&header_path)?;
    opts.params.spots.sample_layout = Some(recording_depth(&mut file).layout);
    let frame_bytes = file.frame_bytes();
    let mut memory = MemorySource::new(distinct, Some(640.0))?;
    let reference = analyze_recording(
        &mut memory,
        &opts,
        &mut |k, t| observer(Phase::Reference, k, t),
        None,
    )
    .detections;
    drop(memory);
    let reference_s = t.elapsed().as_secs_f64();

    observer(Phase::Stream, 0, n);
    let t = Instant::now();
    let streamed = analyze_recording(
        &mut file,
        &opts,
        &mut |k, t| observer(Phase::Stream, k, t),
        None,
    );
    let stream_s = t.elapsed().as_secs_f64();
    drop(file);
    let differs: Vec<usize> = streamed
        .detections
        .iter()
        .enumerate()
        .filter(|(i, row)| !same_but_index(row, &reference[i % d]))
        .map(|(i, _)| i)
        .collect();

    let file_bytes = std::fs::metadata(&mraw_path)
        .map_err(|e| ImagingError::io(&mraw_path, e))?
        .len();
    let mut cuts = Vec::new();
    for (k, cut) in cut_positions(file_bytes, spec.cuts, spec.seed)
        .into_iter()
        .enumerate()
    {
        cuts.push(check_cut(
            spec,
            &mraw_path,
            &header_path,
            cut,
            frame_bytes,
            &opts,
            &streamed,
            &mut |done, total| observer(Phase::Cut(k), done, total),
        )?);
    }
    Ok(MemoryCheckReport {
        mraw_path,
        file_bytes,
        frame_bytes,
        frames: n,
        distinct_frames: d,
        streamed_frames: streamed.detections.len(),
        accepted_frames: streamed
            .detections
            .iter()
            .filter(|r| r.dx_px.is_some())
            .count(),
        stream_end: streamed.end,
        mismatches: differs.len(),
        first_mismatch: differs.first().copied(),
        write_s,
        reference_s,
        stream_s,
        cuts,
    })
}

fn validate(spec: &MemoryCheckSpec) -> Result<()> {
    let bad = |field, message: String| Err(ImagingError::InvalidParameter { field, message });
    if spec.frames == 0 {
        return bad("frames", "must be ≥ 1".into());
    }
    if !(1..=spec.frames).contains(&spec.distinct_frames) {
        return bad(
            "distinct_frames",
            format!("{} (allowed 1..={})", spec.distinct_frames, spec.frames),
        );
    }
    if spec.width_px < 240 || spec.height_px < 200 {
        return bad(
            "size",
            format!(
                "{}×{} px is too small for the nominal rings (at least 240×200)",
                spec.width_px, spec.height_px
            ),
        );
    }
    Ok(())
}

/// The row equals the reference row in everything but the frame index.
fn same_but_index(row: &FrameDetection, reference: &FrameDetection) -> bool {
    let mut r = reference.clone();
    r.index = row.index;
    *row == r
}

/// `count` distinct byte positions in `1..file_bytes`, seeded, longest first.
pub fn cut_positions(file_bytes: u64, count: usize, seed: u64) -> Vec<u64> {
    let mut rng = Rng::new(seed);
    let span = file_bytes.saturating_sub(1);
    let mut cuts: Vec<u64> = (0..count * 4)
        .filter(|_| span > 0)
        .map(|_| 1 + rng.next_u64() % span)
        .collect();
    cuts.sort_unstable_by(|a, b| b.cmp(a));
    cuts.dedup();
    cuts.truncate(count);
    cuts
}

/// Truncate the file to `cut` bytes and analyse up to the cut.
#[allow(clippy::too_many_arguments)]
fn check_cut(
    spec: &MemoryCheckSpec,
    mraw_path: &Path,
    header_path: &Path,
    cut: u64,
    frame_bytes: u64,
    opts: &AnalyzeOptions,
    streamed: &Analysis,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<CutCheck> {
    std::fs::OpenOptions::new()
        .write(true)
        .open(mraw_path)
        .and_then(|f| f.set_len(cut))
        .map_err(|e| ImagingError::io(mraw_path, e))?;
    let want_frame = (cut / frame_bytes) as usize;
    let from_frame = spec
        .frames_before_cut
        .map_or(0, |k| want_frame.saturating_sub(k));
    let t = Instant::now();
    let mut src = MrawSource::open(header_path)?;
    let opts = AnalyzeOptions {
        first_frame: from_frame,
        ..opts.clone()
    };
    let got = analyze_recording(&mut src, &opts, progress, None);
    let kept = got.detections.len();
    let kept_equal = streamed
        .detections
        .get(from_frame..from_frame + kept)
        .is_some_and(|want| want == got.detections.as_slice());
    Ok(CutCheck {
        file_len: cut,
        want_frame,
        from_frame,
        end: got.end,
        kept_frames: kept,
        kept_equal,
        seconds: t.elapsed().as_secs_f64(),
        frame_bytes,
    })
}
