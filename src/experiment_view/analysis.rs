//! "Analyze": the whole recording through `imaging::analyze_source` on its
//! own thread (its own streamed source, so the player keeps scrubbing), with
//! progress and cancel; then the trace Δx(t) in mm, the end of the rotation
//! from the recording's own P1 track, and the overshoot features — the same
//! steps as `overshoot-cli analyze-video`.

use overshoot_core::imaging::{
    AnalyzeOptions, Calibration, FrameDetection, MetadataOverrides, RecordedTraces, analyze_source,
    open_video,
};
use overshoot_core::signal::align::{P1StopParams, stop_from_p1};
use overshoot_core::signal::{FeatureParams, Features, compute_features};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};

/// The finished analysis.
pub struct AnalysisResult {
    /// One per analysed frame (spots not kept).
    pub detections: Vec<FrameDetection>,
    pub calibration: Calibration,
    /// Frame times [s] and Δx [mm] (NaN where rejected).
    pub t_s: Vec<f64>,
    pub dx_mm: Vec<f64>,
    /// The end of the rotation from P1, if it could be found.
    pub t_stop_s: Option<f64>,
    /// Why there is no stop time, when there is none.
    pub stop_note: Option<String>,
    pub features: Result<Features, String>,
    /// Stopped by the user before the end.
    pub cancelled: bool,
    /// Every per-frame column (σ of Δx, the P1 track, confidence), for
    /// the lab view's bands and tracks.
    pub traces: RecordedTraces,
}

impl AnalysisResult {
    pub fn rejected_count(&self) -> usize {
        self.detections
            .iter()
            .filter(|d| d.rejection.is_some())
            .count()
    }
}

/// A running analysis.
pub struct AnalysisJob {
    cancel: Arc<AtomicBool>,
    done: Arc<AtomicUsize>,
    total: Arc<AtomicUsize>,
    result: Receiver<Result<AnalysisResult, String>>,
    /// Keeps the error of a thread that could not start.
    spawn_error: Mutex<Option<String>>,
}

impl AnalysisJob {
    /// Start analysing `path` with `overrides` and `calibration` (already validated).
    pub fn start(
        path: PathBuf,
        overrides: MetadataOverrides,
        calibration: Calibration,
        ctx: &egui::Context,
    ) -> Self {
        let cancel = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicUsize::new(0));
        let total = Arc::new(AtomicUsize::new(0));
        let (tx, result) = mpsc::channel();
        let (c, d, t, ctx) = (cancel.clone(), done.clone(), total.clone(), ctx.clone());
        let spawned = std::thread::Builder::new()
            .name("analyze".into())
            .spawn(move || {
                let outcome = run(&path, &overrides, calibration, &c, &mut |k, n| {
                    d.store(k, Ordering::Relaxed);
                    t.store(n, Ordering::Relaxed);
                    ctx.request_repaint();
                });
                let _ = tx.send(outcome);
                ctx.request_repaint();
            });
        Self {
            cancel,
            done,
            total,
            result,
            spawn_error: Mutex::new(
                spawned
                    .err()
                    .map(|e| format!("cannot start the analysis thread: {e}")),
            ),
        }
    }

    /// Frames done and total.
    pub fn progress(&self) -> (usize, usize) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }

    /// Stop after the current batch (the frames done so far are kept).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelling(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The outcome once the thread has finished.
    pub fn poll(&self) -> Option<Result<AnalysisResult, String>> {
        if let Some(e) = self.spawn_error.lock().ok().and_then(|mut e| e.take()) {
            return Some(Err(e));
        }
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err("the analysis thread stopped".into())),
        }
    }
}

fn run(
    path: &std::path::Path,
    overrides: &MetadataOverrides,
    cal: Calibration,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<AnalysisResult, String> {
    let mut source = open_video(path, overrides).map_err(|e| e.to_string())?;
    let detections = analyze_source(
        source.as_mut(),
        &AnalyzeOptions::default(),
        progress,
        Some(cancel),
    );
    let cancelled = cancel.load(Ordering::Relaxed);
    let traces = RecordedTraces::from_detections(&detections, &cal).map_err(|e| e.to_string())?;
    let (mut t_stop_s, mut stop_note) = (None, None);
    match stop_from_p1(&traces.p1_x, &P1StopParams::default()) {
        Ok(s) => t_stop_s = Some(s.t_stop_s),
        Err(e) => stop_note = Some(format!("no alignment ({e}); times from frame 0")),
    }
    let features = compute_features(&traces.dx, t_stop_s, &FeatureParams::default())
        .map_err(|e| e.to_string());
    let (t_s, dx_mm) = (traces.dx.t_s.clone(), traces.dx.value_mm.clone());
    Ok(AnalysisResult {
        detections,
        calibration: cal,
        t_s,
        dx_mm,
        t_stop_s,
        stop_note,
        features,
        cancelled,
        traces,
    })
}
