//! The Experiment tab of the right panel: the recording player.
//!
//! A recording (anything `imaging::open_video` opens: a folder of
//! PNG/TIFF/BMP frames, a multi-page TIFF, a Photron .cih/.cihx/.mraw) is
//! streamed one frame at a time by [`frame_loader`] on a background thread;
//! the scrubber (slider, left/right arrow keys, play) asks for a frame and the newest request
//! wins. Each shown frame carries the detector's spots and fitted circles
//! ([`frame_overlay`]) and its confidence. [`metadata_editor`] fills in what
//! the file lacks. "Analyze" runs the whole recording through
//! `imaging::analyze_source` off the UI thread ([`analysis`]), then
//! [`trace_plot`] shows Δx(t) with its features and
//! [`confidence_strip`] the per-frame confidence under it. A file that cannot be opened
//! shows the core's message; a frame that cannot be read shows its message
//! (which frame, which byte) while the other frames stay viewable.

pub mod analysis;
pub mod confidence_strip;
pub mod frame_loader;
pub mod frame_overlay;
pub mod metadata_editor;
pub mod open_dialog;
pub mod trace_plot;

use crate::numbers;
use crate::optics_view::latest_wins::LatestWins;
use analysis::{AnalysisJob, AnalysisResult};
use frame_loader::LoadedFrame;
use metadata_editor::MetadataEditor;
use open_dialog::{RecordingDialog, RecordingKind};
use overshoot_core::imaging::{
    Calibration, DetectParams, FrameDetection, MetadataOverrides, VideoMetadata, open_video,
};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Frames per second of "Play" (the display rate, not the camera's).
const PLAY_FPS: f64 = 30.0;

/// The default experiment: the bundled synthetic recording, relative to the
/// source checkout (made by another stage; absent until it is committed).
pub const DEFAULT_RECORDING_DIR: &str = "assets/synthetic_porcine/recording";

/// Where the bundled synthetic recording lives in this source checkout.
pub fn bundled_recording_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_RECORDING_DIR)
}

/// An open recording.
struct Recording {
    path: PathBuf,
    metadata: VideoMetadata,
    overrides: MetadataOverrides,
    calibration: Calibration,
    loader: LatestWins<usize, LoadedFrame>,
    editor: MetadataEditor,
}

/// The Experiment tab.
#[derive(Default)]
pub struct ExperimentView {
    recording: Option<Recording>,
    /// Why the last open failed (the current recording, if any, stays).
    open_error: Option<String>,
    dialog: RecordingDialog,
    /// The text of the path field.
    path_text: String,
    frame_index: usize,
    requested: Option<usize>,
    shown: Option<LoadedFrame>,
    texture: Option<egui::TextureHandle>,
    texture_size: [usize; 2],
    playing: bool,
    last_step: Option<Instant>,
    job: Option<AnalysisJob>,
    analysis: Option<AnalysisResult>,
    analysis_error: Option<String>,
    /// Counts changes of `analysis` (the lab view re-reads it then).
    analysis_generation: u64,
}

impl ExperimentView {
    /// The view with the default experiment open when it is present
    /// ([`bundled_recording_dir`]), empty ("no recording") otherwise.
    pub fn with_default_recording() -> Self {
        let mut view = Self::default();
        let bundled = bundled_recording_dir();
        if bundled.is_dir() {
            view.open(&bundled);
        }
        view
    }

    // --- read access, for tests ------------------------------------------

    /// The path of the open recording.
    pub fn recording_path(&self) -> Option<&Path> {
        self.recording.as_ref().map(|r| r.path.as_path())
    }

    pub fn metadata(&self) -> Option<&VideoMetadata> {
        self.recording.as_ref().map(|r| &r.metadata)
    }

    /// The metadata editor's values applied to the open recording.
    pub fn overrides(&self) -> Option<&MetadataOverrides> {
        self.recording.as_ref().map(|r| &r.overrides)
    }

    /// Apply `overrides` to the open recording as the metadata editor's
    /// Apply does (checked by `Calibration::validate`); the editor shows them.
    pub fn restore_overrides(&mut self, overrides: &MetadataOverrides) -> Result<(), String> {
        let r = self.recording.as_mut().ok_or("no recording open")?;
        let mut metadata = r.metadata.clone();
        metadata.apply(overrides);
        let (calibration, _) = Calibration::from_metadata(&metadata);
        calibration.validate().map_err(|e| e.to_string())?;
        r.overrides = overrides.clone();
        r.calibration = calibration;
        r.editor = MetadataEditor::new(&metadata);
        self.analysis = None;
        self.analysis_generation += 1;
        Ok(())
    }

    pub fn calibration(&self) -> Option<Calibration> {
        self.recording.as_ref().map(|r| r.calibration)
    }

    pub fn open_error(&self) -> Option<&str> {
        self.open_error.as_deref()
    }

    /// The frame the scrubber points at.
    pub fn frame_index(&self) -> usize {
        self.frame_index
    }

    /// The frame on screen: its index and detection, or the read error.
    pub fn shown_frame(&self) -> Option<(usize, Result<&FrameDetection, &str>)> {
        let s = self.shown.as_ref()?;
        Some((
            s.index,
            s.content.as_ref().map(|(_, d)| d).map_err(|e| e.as_str()),
        ))
    }

    pub fn is_loading_frame(&self) -> bool {
        self.recording.as_ref().is_some_and(|r| r.loader.is_busy())
    }

    pub fn is_analyzing(&self) -> bool {
        self.job.is_some()
    }

    pub fn analysis(&self) -> Option<&AnalysisResult> {
        self.analysis.as_ref()
    }

    /// A counter that changes whenever the analysis is replaced or cleared.
    pub fn analysis_generation(&self) -> u64 {
        self.analysis_generation
    }

    pub fn analysis_error(&self) -> Option<&str> {
        self.analysis_error.as_deref()
    }

    pub fn is_dialog_open(&self) -> bool {
        self.dialog.is_open()
    }

    // --- actions -----------------------------------------------------------

    /// Show frame `index` (clamped to the recording).
    pub fn go_to_frame(&mut self, index: usize) {
        let count = self.metadata().map_or(0, |m| m.frame_count);
        self.frame_index = index.min(count.saturating_sub(1));
    }

    /// Ask for a recording with a dialog.
    pub fn open_dialog(&mut self, kind: RecordingKind, ctx: &egui::Context) {
        self.dialog.open(kind, ctx);
    }

    /// Open `path`; on failure the message is shown and the current recording stays.
    pub fn open(&mut self, path: &Path) {
        let source = match open_video(path, &MetadataOverrides::default()) {
            Ok(s) => s,
            Err(e) => {
                self.open_error = Some(format!("cannot open the recording: {e}"));
                return;
            }
        };
        let metadata = source.metadata().clone();
        let (calibration, _) = Calibration::from_metadata(&metadata);
        let mut source = source;
        let params = DetectParams::default();
        let loader = LatestWins::new("recording-frames", move |index: usize| {
            frame_loader::load(source.as_mut(), &params, index)
        });
        self.path_text = path.display().to_string();
        self.recording = Some(Recording {
            path: path.to_path_buf(),
            editor: MetadataEditor::new(&metadata),
            metadata,
            overrides: MetadataOverrides::default(),
            calibration,
            loader,
        });
        self.open_error = None;
        self.frame_index = 0;
        self.requested = None;
        self.shown = None;
        self.playing = false;
        if let Some(job) = self.job.take() {
            job.cancel();
        }
        self.analysis = None;
        self.analysis_error = None;
        self.analysis_generation += 1;
    }

    /// Start "Analyze" on the open recording.
    pub fn start_analysis(&mut self, ctx: &egui::Context) {
        let Some(r) = &self.recording else { return };
        if self.job.is_some() {
            return;
        }
        self.analysis_error = None;
        self.job = Some(AnalysisJob::start(
            r.path.clone(),
            r.overrides.clone(),
            r.calibration,
            ctx,
        ));
    }

    pub fn cancel_analysis(&mut self) {
        if let Some(job) = &self.job {
            job.cancel();
        }
    }

    // --- the frame ---------------------------------------------------------

    /// Take in loaded frames, dialog answers and a finished analysis, and
    /// ask for the frame the scrubber points at (the lab view calls this
    /// when the tab itself is not drawn).
    pub fn tick(&mut self, ctx: &egui::Context) {
        self.poll(ctx);
    }

    /// The frame on screen with its overlays in `height` points (the lab
    /// view's recorded frame).
    pub fn frame_ui(&mut self, ui: &mut egui::Ui, height: f32) {
        self.frame_with_height(ui, height);
    }

    fn poll(&mut self, ctx: &egui::Context) {
        if let Some(path) = self.dialog.poll() {
            self.open(&path);
        }
        if let Some(job) = &self.job
            && let Some(outcome) = job.poll()
        {
            self.job = None;
            match outcome {
                Ok(result) => {
                    self.analysis = Some(result);
                    self.analysis_generation += 1;
                }
                Err(e) => self.analysis_error = Some(e),
            }
        }
        let Some(r) = &mut self.recording else { return };
        if let Some(loaded) = r.loader.poll() {
            if let Ok((image, _)) = &loaded.content {
                let options = egui::TextureOptions::NEAREST;
                self.texture_size = image.size;
                match &mut self.texture {
                    Some(t) => t.set(image.clone(), options),
                    None => {
                        self.texture =
                            Some(ctx.load_texture("recording_frame", image.clone(), options))
                    }
                }
            }
            self.shown = Some(loaded);
        }
        if self.requested != Some(self.frame_index) {
            self.requested = Some(self.frame_index);
            r.loader.submit(ctx, self.frame_index);
        }
    }

    fn keys_and_play(&mut self, ctx: &egui::Context) {
        let Some(count) = self.metadata().map(|m| m.frame_count) else {
            return;
        };
        if !ctx.egui_wants_keyboard_input() {
            let (left, right) = ctx.input(|i| {
                (
                    i.key_pressed(egui::Key::ArrowLeft),
                    i.key_pressed(egui::Key::ArrowRight),
                )
            });
            if left {
                self.playing = false;
                self.go_to_frame(self.frame_index.saturating_sub(1));
            }
            if right {
                self.playing = false;
                self.go_to_frame(self.frame_index + 1);
            }
        }
        if self.playing {
            let due = self
                .last_step
                .is_none_or(|t| t.elapsed().as_secs_f64() >= 1.0 / PLAY_FPS);
            let caught_up = self
                .shown
                .as_ref()
                .is_some_and(|s| s.index == self.frame_index);
            if due && caught_up {
                if self.frame_index + 1 >= count {
                    self.playing = false;
                } else {
                    self.frame_index += 1;
                    self.last_step = Some(Instant::now());
                }
            }
            ctx.request_repaint_after(Duration::from_secs_f64(1.0 / PLAY_FPS));
        }
    }

    /// Draw the tab.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.poll(&ctx);
        self.keys_and_play(&ctx);
        self.path_field(ui);
        if let Some(e) = &self.open_error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        if self.recording.is_none() {
            self.empty_state(ui);
            return;
        }
        self.header(ui);
        ui.separator();
        self.scrubber(ui);
        self.frame(ui);
        ui.separator();
        self.analysis_ui(ui);
    }

    /// "Recording: [path] Open" — type or paste a path, Enter or Open.
    fn path_field(&mut self, ui: &mut egui::Ui) {
        let mut open = false;
        ui.horizontal(|ui| {
            let label = ui.label("Recording");
            let field = ui
                .add(
                    egui::TextEdit::singleline(&mut self.path_text)
                        .desired_width((ui.available_width() - 120.0).max(120.0))
                        .hint_text("folder of frames, .cih/.cihx/.mraw or .tif"),
                )
                .labelled_by(label.id);
            open |= field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            open |= ui.button("Open").clicked();
            if ui
                .add_enabled(!self.dialog.is_open(), egui::Button::new("…"))
                .on_hover_text("choose a recording file")
                .clicked()
            {
                self.dialog.open(RecordingKind::File, ui.ctx());
            }
        });
        let text = self.path_text.trim().to_string();
        if open && !text.is_empty() {
            self.open(Path::new(&text));
        }
    }

    fn empty_state(&mut self, ui: &mut egui::Ui) {
        ui.label(egui::RichText::new("No recording").strong());
        ui.label("File > Open recording… takes a folder of PNG/TIFF/BMP frames, a multi-page TIFF or a Photron .cih/.cihx/.mraw.");
        let bundled = bundled_recording_dir();
        if bundled.is_dir() && ui.button("Open the bundled synthetic recording").clicked() {
            self.open(&bundled);
        }
    }

    fn header(&mut self, ui: &mut egui::Ui) {
        let Some(r) = &mut self.recording else { return };
        let m = &r.metadata;
        ui.horizontal_wrapped(|ui| {
            if m.synthetic {
                ui.label(
                    egui::RichText::new(" SYNTHETIC recording ")
                        .strong()
                        .color(egui::Color32::BLACK)
                        .background_color(egui::Color32::from_rgb(255, 196, 0)),
                )
                .on_hover_text(
                    "rendered by software, not filmed (the recording's sidecar says so)",
                );
            }
            let name = r
                .path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| r.path.display().to_string());
            ui.label(egui::RichText::new(name).strong())
                .on_hover_text(r.path.display().to_string());
            ui.label(format!(
                "{} · {} frames · {}×{} px · {}-bit{}",
                m.format,
                m.frame_count,
                m.width_px,
                m.height_px,
                m.bit_depth,
                m.camera
                    .as_deref()
                    .map(|c| format!(" · {c}"))
                    .unwrap_or_default()
            ));
        });
        let applied = egui::CollapsingHeader::new(format!(
            "Metadata: {} fps · {} µm · {}× = {:.4} mm/px",
            r.calibration.fps,
            r.calibration.pixel_pitch_um,
            r.calibration.magnification,
            r.calibration.mm_per_px()
        ))
        .id_salt("recording_metadata_header")
        .show(ui, |ui| {
            if let Some((overrides, calibration)) = r.editor.ui(ui, &r.metadata) {
                r.overrides = overrides;
                r.calibration = calibration;
                true
            } else {
                false
            }
        });
        if applied.body_returned == Some(true) {
            // A trace in the old calibration would be misleading.
            self.analysis = None;
            self.analysis_generation += 1;
        }
    }

    fn scrubber(&mut self, ui: &mut egui::Ui) {
        let count = self.metadata().map_or(0, |m| m.frame_count);
        let cal = self
            .calibration()
            .unwrap_or_else(Calibration::study_default);
        ui.horizontal(|ui| {
            if ui
                .button("< Prev")
                .on_hover_text("previous frame (left arrow key)")
                .clicked()
            {
                self.playing = false;
                self.go_to_frame(self.frame_index.saturating_sub(1));
            }
            let play = if self.playing { "Pause" } else { "Play" };
            if ui.button(play).clicked() {
                self.playing = !self.playing;
                if self.playing && self.frame_index + 1 >= count {
                    self.frame_index = 0;
                }
            }
            if ui
                .button("Next >")
                .on_hover_text("next frame (right arrow key)")
                .clicked()
            {
                self.playing = false;
                self.go_to_frame(self.frame_index + 1);
            }
            let mut index = self.frame_index;
            let slider = egui::Slider::new(&mut index, 0..=count.saturating_sub(1)).text("frame");
            if ui.add(slider).changed() {
                self.playing = false;
                self.go_to_frame(index);
            }
            ui.label(format!(
                "t = {:.2} ms",
                cal.frame_time_s(self.frame_index) * 1e3
            ));
            if self.is_loading_frame() {
                ui.spinner();
            }
        });
    }

    fn frame(&mut self, ui: &mut egui::Ui) {
        let height = ((ui.available_height() - 80.0) * 0.55).max(180.0);
        self.frame_with_height(ui, height);
    }

    fn frame_with_height(&mut self, ui: &mut egui::Ui, height: f32) {
        let Some(shown) = &self.shown else {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("reading the first frame…");
            });
            return;
        };
        match &shown.content {
            Err(message) => {
                ui.colored_label(
                    ui.visuals().error_fg_color,
                    format!("frame {} cannot be read: {message}", shown.index),
                );
                ui.label("The other frames stay viewable: move the scrubber.");
            }
            Ok((_, detection)) => {
                let cal = self
                    .calibration()
                    .unwrap_or_else(Calibration::study_default);
                numbers::label(
                    ui,
                    detection_summary(detection, cal.mm_per_px()),
                    &[(
                        detection.confidence,
                        "the detector gave this frame no confidence (no pattern to score)",
                    )],
                );
                if let Some(texture) = &self.texture {
                    frame_overlay::show(ui, texture, self.texture_size, detection, height);
                }
            }
        }
    }

    fn analysis_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let mut cancel = false;
        let mut start = false;
        ui.horizontal(|ui| match &self.job {
            Some(job) => {
                let (done, total) = job.progress();
                let fraction = if total > 0 {
                    done as f32 / total as f32
                } else {
                    0.0
                };
                ui.add(
                    egui::ProgressBar::new(fraction)
                        .desired_width(180.0)
                        .text(format!("analyzing {done}/{total} frames")),
                );
                let cancelling = job.is_cancelling();
                if ui
                    .add_enabled(!cancelling, egui::Button::new("Cancel analysis"))
                    .clicked()
                {
                    cancel = true;
                }
            }
            None => {
                if ui
                    .button("Analyze")
                    .on_hover_text(
                        "detect P1 and P4 in every frame, then the trace and its features",
                    )
                    .clicked()
                {
                    start = true;
                }
            }
        });
        if cancel {
            self.cancel_analysis();
        }
        if start {
            self.start_analysis(&ctx);
        }
        if let Some(e) = &self.analysis_error {
            ui.colored_label(ui.visuals().error_fg_color, format!("analysis failed: {e}"));
        }
        let Some(result) = &self.analysis else { return };
        ui.label(analysis_summary(result));
        let height = (ui.available_height() - 8.0).max(140.0);
        if let Some(frame) = trace_plot::show(ui, result, self.frame_index, height) {
            self.playing = false;
            self.go_to_frame(frame);
        }
    }
}

fn detection_summary(d: &FrameDetection, mm_per_px: f64) -> String {
    let mut s = format!(
        "frame {} · {} spots · confidence {}",
        d.index,
        d.n_spots,
        numbers::fixed(d.confidence, 2)
    );
    match (&d.rejection, d.dx_px) {
        (Some(r), _) => s.push_str(&format!(" · rejected: {}", rejection_text(r))),
        (None, Some(dx)) => {
            s.push_str(&format!(
                " · Δx P4−P1 = {}",
                numbers::with_unit(numbers::signed(dx * mm_per_px, 4), "mm")
            ));
            if let Some(sigma) = d.sigma_dx_px {
                s.push_str(&format!(
                    " ± {}",
                    numbers::with_unit(numbers::fixed(sigma * mm_per_px, 4), "mm")
                ));
            }
        }
        (None, None) => {}
    }
    s
}

fn rejection_text(r: &overshoot_core::imaging::Rejection) -> String {
    use overshoot_core::imaging::Rejection;
    match r {
        Rejection::ReadError(m) => format!("cannot read: {m}"),
        Rejection::NoRing => "no ring of spots found".into(),
        Rejection::NoP4 => "P1 found, no ring qualifies as P4".into(),
        Rejection::PoorFit { sigma_dx_px } => {
            format!(
                "fit too uncertain (σΔx = {})",
                numbers::with_unit(numbers::fixed(*sigma_dx_px, 3), "px")
            )
        }
    }
}

fn analysis_summary(r: &AnalysisResult) -> String {
    let mut s = format!(
        "{} frames analysed, {} rejected{}",
        r.detections.len(),
        r.rejected_count(),
        if r.cancelled {
            " (cancelled: partial)"
        } else {
            ""
        }
    );
    if let Some(note) = &r.stop_note {
        s.push_str(&format!(" · {note}"));
    }
    match &r.features {
        Ok(f) => {
            s.push_str(&format!(
                "\nY_peak {} at {}",
                numbers::with_unit(numbers::signed(f.y_peak_mm, 4), "mm"),
                numbers::with_unit(numbers::fixed(f.t_peak_s * 1e3, 1), "ms")
            ));
            let opt = |v: Option<f64>| {
                numbers::optional(v, |v| numbers::with_unit(numbers::fixed(v * 1e3, 2), "ms"))
            };
            s.push_str(&format!(
                " · t½ {} · t¼ {} · settling {}",
                opt(f.t_half_s),
                opt(f.t_quarter_s),
                opt(f.settling_time_s)
            ));
        }
        Err(e) => s.push_str(&format!("\nno features: {e}")),
    }
    s
}
