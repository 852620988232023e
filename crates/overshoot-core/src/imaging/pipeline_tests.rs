//! Tests of the streamed analysis pipeline ([`super::pipeline`]): the result
//! is the sequential one whatever the worker count (8-, 12-, 16-bit MRAW,
//! folder of PNG, multi-page TIFF), cancel leaves a contiguous prefix, and a
//! file truncated in the middle of the run keeps the frames before the cut
//! and names the frame and bytes of the others.

use super::mraw::{HeaderKind, MrawSource, MrawWriter};
use super::testrender::{RenderSpec, render};
use super::tiff_stack::write_tiff_stack;
use super::{
    AnalysisEnd, AnalyzeOptions, DetectParams, Frame, FrameDetection, FrameSource,
    MetadataOverrides, Rejection, VideoMetadata, analyze_recording, analyze_source, detect_frame,
    open_video,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("overshoot-pipeline-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `n` small frames (420×420) with both rings, moving a little per frame.
fn frames(n: usize, bit_depth: u8) -> Vec<Frame> {
    (0..n)
        .map(|i| {
            let mut s = RenderSpec::nominal().at_bit_depth(bit_depth);
            s.width_px = 420;
            s.height_px = 420;
            s.strays.clear();
            s.seed = 5 + i as u64;
            s.place(205.3 + 0.3 * i as f64, 210.8, 11.7 + 0.2 * i as f64, 2.1);
            render(&s, i).0
        })
        .collect()
}

fn write_mraw(dir: &Path, frames: &[Frame], color_bit: u8) -> PathBuf {
    let mut w = MrawWriter::create(
        &dir.join("rec"),
        420,
        420,
        color_bit,
        640.0,
        HeaderKind::Cih,
    )
    .unwrap();
    for f in frames {
        w.write_frame(f).unwrap();
    }
    w.finish().unwrap().1
}

/// The reference: one frame at a time through `read_frame`, no threads.
fn sequential(source: &mut dyn FrameSource) -> Vec<FrameDetection> {
    let p = DetectParams::default();
    (0..source.frame_count())
        .map(|i| match source.read_frame(i) {
            Ok(f) => detect_frame(&f, &p, false),
            Err(e) => FrameDetection::read_error(i, e.to_string()),
        })
        .collect()
}

fn analyze(path: &Path, workers: usize, batch_frames: usize) -> Vec<FrameDetection> {
    let mut src = open_video(path, &MetadataOverrides::default()).unwrap();
    let opts = AnalyzeOptions {
        workers,
        batch_frames,
        ..AnalyzeOptions::default()
    };
    analyze_source(src.as_mut(), &opts, &mut |_, _| {}, None)
}

fn assert_same_for_every_worker_count(path: &Path) {
    let mut src = open_video(path, &MetadataOverrides::default()).unwrap();
    let want = sequential(src.as_mut());
    assert!(want.iter().all(|d| d.dx_px.is_some()), "{want:?}");
    for workers in [1, 2, 3, 5] {
        for batch in [1, 4] {
            let got = analyze(path, workers, batch);
            assert_eq!(got, want, "{} workers {workers}", path.display());
        }
    }
}

#[test]
fn pipelined_result_equals_sequential_on_mraw_8_12_16_bit() {
    for (bits, depth) in [(8, 8), (12, 12), (16, 16)] {
        let dir = tmp(&format!("det-{bits}"));
        let hdr = write_mraw(&dir, &frames(9, depth), bits);
        assert_same_for_every_worker_count(&hdr);
    }
}

#[test]
fn pipelined_result_equals_sequential_on_png_folder_and_tiff_stack() {
    let f = frames(6, 8);
    let dir = tmp("det-png");
    for (i, fr) in f.iter().enumerate() {
        let super::Pixels::U8(d) = &fr.pixels else {
            panic!("8-bit render")
        };
        image::GrayImage::from_raw(420, 420, d.clone())
            .unwrap()
            .save(dir.join(format!("f{i}.png")))
            .unwrap();
    }
    assert_same_for_every_worker_count(&dir);
    let tif = tmp("det-tiff").join("stack.tif");
    write_tiff_stack(&tif, &f).unwrap();
    assert_same_for_every_worker_count(&tif);
}

#[test]
fn read_frame_into_reuses_buffers_and_matches_read_frame() {
    // One buffer carried across 8-, 12- and 16-bit recordings.
    let mut buf = Frame::empty();
    for (bits, depth) in [(8, 8), (12, 12), (16, 16), (8, 8)] {
        let dir = tmp(&format!("into-{bits}-{depth}"));
        let hdr = write_mraw(&dir, &frames(3, depth), bits);
        let mut src = MrawSource::open(&hdr).unwrap();
        let mut other = src.parallel_reader().unwrap();
        for i in [2, 0, 1] {
            let want = src.read_frame(i).unwrap();
            other.read_frame_into(i, &mut buf).unwrap();
            assert_eq!(buf, want, "{bits}-bit frame {i}");
        }
    }
}

/// A source that raises the cancel flag when frame `at` is read (as the
/// GUI's Cancel button would, from another thread, at that moment).
struct CancelAt {
    inner: Box<dyn FrameSource>,
    flag: Arc<AtomicBool>,
    at: usize,
}

impl FrameSource for CancelAt {
    fn metadata(&self) -> &VideoMetadata {
        self.inner.metadata()
    }
    fn read_frame(&mut self, i: usize) -> super::Result<Frame> {
        if i == self.at {
            self.flag.store(true, Ordering::Relaxed);
        }
        self.inner.read_frame(i)
    }
    fn read_frame_into(&mut self, i: usize, frame: &mut Frame) -> super::Result<()> {
        if i == self.at {
            self.flag.store(true, Ordering::Relaxed);
        }
        self.inner.read_frame_into(i, frame)
    }
    fn parallel_reader(&self) -> Option<Box<dyn FrameSource>> {
        Some(Box::new(CancelAt {
            inner: self.inner.parallel_reader()?,
            flag: Arc::clone(&self.flag),
            at: self.at,
        }))
    }
}

#[test]
fn cancel_mid_run_returns_a_contiguous_prefix_equal_to_sequential() {
    let dir = tmp("cancel");
    let hdr = write_mraw(&dir, &frames(24, 8), 8);
    let want = sequential(&mut MrawSource::open(&hdr).unwrap());
    for workers in [1, 2, 4] {
        let flag = Arc::new(AtomicBool::new(false));
        let mut src = CancelAt {
            inner: Box::new(MrawSource::open(&hdr).unwrap()),
            flag: Arc::clone(&flag),
            at: 6,
        };
        let opts = AnalyzeOptions {
            workers,
            batch_frames: 3,
            ..AnalyzeOptions::default()
        };
        let mut calls = Vec::new();
        let got = analyze_source(
            &mut src,
            &opts,
            &mut |done, total| calls.push((done, total)),
            Some(&flag),
        );
        // Frame 6 and the frames already claimed finish; each worker may
        // have claimed one more just before the flag rose; no more after.
        assert!(
            got.len() >= 7 && got.len() <= 7 + workers,
            "{workers} workers: {} frames",
            got.len()
        );
        assert_eq!(got[..], want[..got.len()], "{workers} workers");
        assert!(calls.iter().all(|&(_, t)| t == 24), "{calls:?}");
        assert_eq!(calls.last().unwrap().0, got.len(), "{calls:?}");
        assert!(calls.windows(2).all(|w| w[0].0 < w[1].0), "{calls:?}");
    }
    // Cancelled before the start: nothing is read, progress still reports.
    let cancel = AtomicBool::new(true);
    let mut last = None;
    let got = analyze_source(
        &mut MrawSource::open(&hdr).unwrap(),
        &AnalyzeOptions::default(),
        &mut |d, t| last = Some((d, t)),
        Some(&cancel),
    );
    assert!(got.is_empty());
    assert_eq!(last, Some((0, 24)));
}

#[test]
fn truncated_mraw_mid_pipeline_keeps_early_frames_and_stops_at_the_cut() {
    let dir = tmp("trunc");
    let hdr = write_mraw(&dir, &frames(12, 8), 8);
    let want = sequential(&mut MrawSource::open(&hdr).unwrap());
    let mraw = hdr.with_extension("mraw");
    let bytes = std::fs::read(&mraw).unwrap();
    let frame_bytes = 420 * 420;
    // Cut inside frame 7.
    let cut = 7 * frame_bytes + 1000;
    std::fs::write(&mraw, &bytes[..cut]).unwrap();
    for workers in [1, 2, 3] {
        let mut src = open_video(&hdr, &MetadataOverrides::default()).unwrap();
        let opts = AnalyzeOptions {
            workers,
            batch_frames: 2,
            ..AnalyzeOptions::default()
        };
        let got = analyze_recording(src.as_mut(), &opts, &mut |_, _| {}, None);
        assert_eq!(got.detections[..], want[..7], "{workers} workers");
        let AnalysisEnd::Truncated(t) = &got.end else {
            panic!("{workers} workers: {:?}", got.end)
        };
        assert_eq!(
            (t.frame, t.offset, t.end, t.file_len),
            (7, 7 * 420 * 420, 8 * 420 * 420, cut as u64)
        );
        // As rows: the complete frames, then the truncated one naming its
        // frame and bytes; nothing after it.
        let rows = analyze(&hdr, workers, 2);
        assert_eq!(rows.len(), 8);
        assert_eq!(rows[..7], want[..7]);
        match &rows[7].rejection {
            Some(Rejection::ReadError(m)) => {
                assert!(m.contains("frame 7 is truncated"), "{m}");
                assert!(m.contains(&format!("bytes {}..", 7 * frame_bytes)), "{m}");
            }
            other => panic!("frame 7: {other:?}"),
        }
    }
    // Analysed from after the cut: nothing kept, the first frame named.
    let mut src = open_video(&hdr, &MetadataOverrides::default()).unwrap();
    let opts = AnalyzeOptions {
        first_frame: 9,
        ..AnalyzeOptions::default()
    };
    let got = analyze_recording(src.as_mut(), &opts, &mut |_, _| {}, None);
    assert!(got.detections.is_empty());
    assert!(
        matches!(&got.end, AnalysisEnd::Truncated(t) if t.frame == 9),
        "{:?}",
        got.end
    );
}
