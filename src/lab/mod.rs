//! The lab view: model and recording side by side on one time axis.
//!
//! ```text
//! ┌ controls ──────┬ recorded frame ─┬ simulated frame ─┬ deformed mesh ─┐
//! │ Parameters |   │ (detected spots │ (rendered at the │ (full FE run at │
//! │ Fit | Diagnose │  and circles)   │  same instant)   │  that instant)  │
//! │                ├─────────────────┴──────────────────┴─────────────────┤
//! │                │ scrubber · Play · alignment offset · which model     │
//! │                │ Δx recorded ± σ, simulated · P1 · residual · conf.   │
//! └────────────────┴──────────────────────────────────────────────────────┘
//! ```
//!
//! Everything is on the **stop axis** τ = t − t_stop (recording: its stop
//! from the P1 track; model: its nominal stop plus the alignment offset δ,
//! see [`simulated`]). One cursor τ drives the recorded frame (the nearest
//! analysed frame), the simulated frame (the model's pose at τ), the mesh
//! (the full run's stored frame nearest to τ) and the cursor line of every
//! plot.
//!
//! The simulated trace comes from one of two models, and the view says
//! which: the **fast parametric model** (built once per base scene, then
//! every parameter edit re-evaluates it off the UI thread, latest wins), or
//! a **full FE run** of the app's simulation (on demand, progress and
//! cancel), which replaces the preview while it belongs to the current
//! scene. The mesh view deforms only with a full run: the fast model gives
//! the lens pose, not the fields.
//!
//! - [`fast_model`]: the fast model's box, build and scope.
//! - [`params`]: the live parameter sliders.
//! - [`simulated`] / [`recorded`]: both sides on the stop axis.
//! - [`sim_frame`]: the simulated camera frame at the cursor.
//! - [`timeline`]: the plots.
//! - [`fit_panel`] / [`diagnose_panel`]: fit and diagnosis in the app;
//!   [`fit_report`]: a fit's report table; [`features_target`] /
//!   [`features_fit`]: the Fit panel's features target and its result.
//! - [`guide`]: the first-run panel.
//! - [`plot_png`]: "Save plots as PNG"; "Save plots as SVG" writes the
//!   time axis's panels as vector graphics (`timeline::timeline_svg`,
//!   `overshoot_core::plot_svg`).

pub mod diagnose_panel;
pub mod fast_model;
pub mod features_fit;
pub mod features_target;
pub mod fit_panel;
pub mod fit_report;
pub mod guide;
pub mod outcome;
pub mod params;
pub mod plot_png;
pub mod recorded;
pub mod sim_frame;
pub mod simulated;
pub mod timeline;

use crate::command::Command;
use crate::experiment_view::ExperimentView;
use crate::simulation::{SimCommand, Simulation};
use crate::worker::{JobContext, JobOutcome, JobProgress, JobSlot, LatestJob};
use diagnose_panel::{DiagnoseInputs, DiagnosePanel};
use fast_model::{BuiltFastModel, FastModelSettings};
use fit_panel::{FitInputs, FitPanel};
use overshoot_core::model::{FastModel, Motion};
use overshoot_core::scene::Scene;
use recorded::Recorded;
use simulated::{Sampling, SimSource, SimTraces};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The tabs of the lab's control panel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LabPanel {
    #[default]
    Parameters,
    Fit,
    Diagnose,
}

/// Playback speeds: simulated seconds per wall second.
const SPEEDS: [f64; 4] = [0.02, 0.05, 0.1, 0.25];

/// What the preview job evaluates.
enum PreviewInput {
    /// The fast model at the request's scene.
    Fast(Arc<FastModel>),
    /// A motion already simulated (a full run).
    Motion(Arc<Motion>, SimSource),
}

struct PreviewRequest {
    scene: Scene,
    sampling: Sampling,
    input: PreviewInput,
    /// When it was asked for: the frame after the edit (for the latency figure).
    asked: Instant,
}

struct PreviewResult {
    traces: Result<SimTraces, String>,
    asked: Instant,
}

/// The last fast-model motion, so a new offset re-samples without a new
/// evaluation.
type MotionCache = Arc<Mutex<Option<(Scene, Arc<Motion>)>>>;

fn preview_work(cache: &MotionCache, request: PreviewRequest, job: &JobContext) -> PreviewResult {
    let asked = request.asked;
    let traces = (|| {
        let (motion, source, motion_ms) = match request.input {
            PreviewInput::Fast(fast) => {
                let cached = cache.lock().ok().and_then(|c| {
                    c.as_ref()
                        .filter(|(s, _)| *s == request.scene)
                        .map(|c| c.1.clone())
                });
                let dimension = fast.parametric().dimension();
                match cached {
                    Some(m) => (m, SimSource::Fast { dimension }, 0.0),
                    None => {
                        job.report(0.1, "evaluating the fast model");
                        let (m, ms) = simulated::fast_motion(&fast, &request.scene)?;
                        let m = Arc::new(m);
                        if let Ok(mut c) = cache.lock() {
                            *c = Some((request.scene.clone(), m.clone()));
                        }
                        (m, SimSource::Fast { dimension }, ms)
                    }
                }
            }
            PreviewInput::Motion(m, source) => (m, source, 0.0),
        };
        job.report(0.8, "tracing the camera frames");
        simulated::sample(&request.scene, motion, source, request.sampling, motion_ms)
    })();
    PreviewResult { traces, asked }
}

/// What the lab reads of the rest of the app each frame.
pub struct LabWorld<'a> {
    pub scene: &'a Scene,
    pub experiment: &'a mut ExperimentView,
    pub simulation: &'a Simulation,
    /// The stored run is of another scene or mesh.
    pub sim_stale: bool,
}

/// Which simulated input the lab wants shown, for change detection.
#[derive(Clone, Debug, PartialEq)]
enum Wanted {
    Nothing(String),
    Fast {
        scene: Box<Scene>,
        sampling_key: [u64; 3],
    },
    Full {
        run_id: u64,
        sampling_key: [u64; 3],
    },
}

/// The lab view (see the module doc).
pub struct LabView {
    pub settings: FastModelSettings,
    pub panel: LabPanel,
    build: JobSlot<Result<BuiltFastModel, String>>,
    fast: Option<BuiltFastModel>,
    fast_error: Option<String>,
    preview: Option<LatestJob<PreviewRequest, PreviewResult>>,
    cache: MotionCache,
    wanted: Option<Wanted>,
    shown: Option<SimTraces>,
    preview_error: Option<String>,
    /// Edit -> redraw latency of the last preview (ms).
    last_latency_ms: Option<f64>,
    /// Full runs already turned into traces.
    full_motion: Option<(u64, Arc<Motion>)>,
    recorded: Option<Recorded>,
    recorded_generation: Option<u64>,
    auto_analyzed: Option<std::path::PathBuf>,
    /// The cursor on the stop axis (s).
    pub cursor_s: f64,
    pub playing: bool,
    pub speed: f64,
    /// Alignment offset δ (s), see [`simulated`].
    pub offset_s: f64,
    sim_frame: sim_frame::SimFrame,
    param_errors: BTreeMap<String, String>,
    pub fit: FitPanel,
    pub diagnose: DiagnosePanel,
    pub guide: guide::Guide,
    /// Seek the simulation's cursor to this motion time when it changes.
    last_seek_s: Option<f64>,
    /// Where "Save plots as PNG" writes, and what happened last time.
    pub png_path: String,
    png_message: plot_png::ExportMessage,
    /// Where "Save plots as SVG" writes, and what happened last time.
    pub svg_path: String,
    svg_message: Option<Result<String, String>>,
}

impl Default for LabView {
    fn default() -> Self {
        Self::new(FastModelSettings::default())
    }
}

impl LabView {
    pub fn new(settings: FastModelSettings) -> Self {
        Self {
            settings,
            panel: LabPanel::default(),
            build: JobSlot::default(),
            fast: None,
            fast_error: None,
            preview: None,
            cache: Arc::new(Mutex::new(None)),
            wanted: None,
            shown: None,
            preview_error: None,
            last_latency_ms: None,
            full_motion: None,
            recorded: None,
            recorded_generation: None,
            auto_analyzed: None,
            cursor_s: 0.0,
            playing: false,
            speed: 0.05,
            offset_s: 0.0,
            sim_frame: sim_frame::SimFrame::default(),
            param_errors: BTreeMap::new(),
            fit: FitPanel::default(),
            diagnose: DiagnosePanel::default(),
            guide: guide::Guide::default(),
            last_seek_s: None,
            png_path: std::env::temp_dir()
                .join("overshoot-lab-plots.png")
                .display()
                .to_string(),
            png_message: Arc::new(Mutex::new(None)),
            svg_path: std::env::temp_dir()
                .join("overshoot-lab-plots.svg")
                .display()
                .to_string(),
            svg_message: None,
        }
    }

    /// The outcome of the last "Save plots as SVG".
    pub fn svg_message(&self) -> Option<&Result<String, String>> {
        self.svg_message.as_ref()
    }

    /// The outcome of the last "Save plots as PNG", once written.
    pub fn png_message(&self) -> Option<Result<String, String>> {
        self.png_message.lock().ok().and_then(|m| m.clone())
    }

    // --- read access, for tests ---------------------------------------------

    /// The simulated traces on screen.
    pub fn simulated(&self) -> Option<&SimTraces> {
        self.shown.as_ref()
    }

    pub fn recorded(&self) -> Option<&Recorded> {
        self.recorded.as_ref()
    }

    pub fn fast_model(&self) -> Option<&BuiltFastModel> {
        self.fast.as_ref()
    }

    pub fn fast_model_error(&self) -> Option<&str> {
        self.fast_error.as_deref()
    }

    pub fn is_building(&self) -> bool {
        self.build.is_busy()
    }

    pub fn build_progress(&self) -> Option<JobProgress> {
        self.build.progress()
    }

    /// The preview has not delivered the newest request yet.
    pub fn is_previewing(&self) -> bool {
        self.preview.as_ref().is_some_and(LatestJob::is_busy)
    }

    pub fn preview_error(&self) -> Option<&str> {
        self.preview_error.as_deref()
    }

    pub fn last_latency_ms(&self) -> Option<f64> {
        self.last_latency_ms
    }

    pub fn param_error(&self, key: &str) -> Option<&str> {
        self.param_errors.get(key).map(String::as_str)
    }

    pub fn sim_frame(&self) -> &sim_frame::SimFrame {
        &self.sim_frame
    }

    // --- actions --------------------------------------------------------------

    /// Build the fast model of `scene` (cancels a running build).
    pub fn start_build(&mut self, scene: &Scene, ctx: &egui::Context) {
        let base = scene.clone();
        let settings = self.settings.clone();
        let ctx = ctx.clone();
        self.fast_error = None;
        self.build.start(
            "fast-model",
            move || ctx.request_repaint(),
            move |job| fast_model::build(base, settings, job),
        );
    }

    pub fn cancel_build(&mut self) {
        self.build.cancel();
    }

    /// The ranges the sliders span: the built model's, else the planned box.
    fn ranges(&self, scene: &Scene) -> Vec<overshoot_core::model::fast::KeyRange> {
        match &self.fast {
            Some(f) => f.ranges.clone(),
            None => fast_model::ranges_for(&self.settings, scene),
        }
    }

    // --- per frame --------------------------------------------------------------

    /// Poll the jobs, keep the recording and the model in step, move the
    /// play head. Never waits for a worker.
    pub fn tick(
        &mut self,
        ctx: &egui::Context,
        world: &mut LabWorld<'_>,
        commands: &mut Vec<Command>,
    ) {
        world.experiment.tick(ctx);
        self.poll_build();
        self.fit.poll();
        self.diagnose.poll();
        self.take_recording(ctx, world);
        self.request_preview(ctx, world);
        self.poll_preview();
        self.advance(ctx);
        self.sync(ctx, world, commands);
        self.sim_frame.poll(ctx);
        if self.build.is_busy()
            || self.is_previewing()
            || self.fit.is_running()
            || self.diagnose.is_running()
        {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    fn poll_build(&mut self) {
        match self.build.poll() {
            Some(JobOutcome::Done(Ok(built))) => {
                self.fast = Some(built);
                self.fast_error = None;
                self.wanted = None;
                if let Ok(mut c) = self.cache.lock() {
                    *c = None;
                }
            }
            Some(JobOutcome::Done(Err(e))) | Some(JobOutcome::Lost(e)) => {
                self.fast_error = Some(e);
            }
            None => {}
        }
    }

    fn take_recording(&mut self, ctx: &egui::Context, world: &mut LabWorld<'_>) {
        let generation = world.experiment.analysis_generation();
        if self.recorded_generation != Some(generation) {
            self.recorded_generation = Some(generation);
            let source = world
                .experiment
                .recording_path()
                .map_or_else(String::new, |p| p.display().to_string());
            self.recorded = world
                .experiment
                .analysis()
                .map(|a| Recorded::from_analysis(a, source));
            self.wanted = None;
            if let Some((a, b)) = self.recorded.as_ref().and_then(Recorded::span_s) {
                self.cursor_s = self.cursor_s.clamp(a, b);
            }
        }
        // Analyse a newly opened recording once, without being asked.
        let path = world.experiment.recording_path().map(|p| p.to_path_buf());
        if path.is_some()
            && self.auto_analyzed != path
            && world.experiment.analysis().is_none()
            && !world.experiment.is_analyzing()
        {
            self.auto_analyzed = path;
            world.experiment.start_analysis(ctx);
        }
    }

    /// Which simulated input belongs on screen now.
    fn wanted(&self, world: &LabWorld<'_>) -> Wanted {
        let Some(rec) = &self.recorded else {
            return Wanted::Nothing("no analysed recording yet".into());
        };
        let exposure = world.scene.camera.exposure.si();
        let Some(s) = rec.sampling(exposure, self.offset_s) else {
            return Wanted::Nothing("the recording has no frames".into());
        };
        let sampling_key = [
            s.first_tau_s.to_bits(),
            s.exposure_s.to_bits(),
            s.offset_s.to_bits(),
        ];
        if let Some(run) = world.simulation.run()
            && !world.sim_stale
            && run.scene == *world.scene
            && run.lens_pose.len() > 1
        {
            return Wanted::Full {
                run_id: world.simulation.run_id(),
                sampling_key,
            };
        }
        match &self.fast {
            None => Wanted::Nothing("the fast model is not built yet (Build the fast model) and there is no full FE run of this scene".into()),
            Some(f) => match fast_model::mismatch(f.model.base_scene(), world.scene) {
                Some(why) => Wanted::Nothing(why),
                None => Wanted::Fast {
                    scene: Box::new(world.scene.clone()),
                    sampling_key,
                },
            },
        }
    }

    fn request_preview(&mut self, ctx: &egui::Context, world: &LabWorld<'_>) {
        let wanted = self.wanted(world);
        if self.wanted.as_ref() == Some(&wanted) {
            return;
        }
        self.wanted = Some(wanted.clone());
        let Some(sampling) = self
            .recorded
            .as_ref()
            .and_then(|r| r.sampling(world.scene.camera.exposure.si(), self.offset_s))
        else {
            return;
        };
        let input = match wanted {
            Wanted::Nothing(why) => {
                // A fast preview of another scene stays only as long as it
                // is labelled; a preview of a wrong scene is never shown.
                if self.shown.as_ref().is_some_and(|s| s.scene != *world.scene) {
                    self.shown = None;
                }
                self.preview_error = Some(why);
                return;
            }
            Wanted::Fast { .. } => match &self.fast {
                Some(f) => PreviewInput::Fast(f.model.clone()),
                None => return,
            },
            Wanted::Full { run_id, .. } => {
                let Some(run) = world.simulation.run() else {
                    return;
                };
                let motion = match &self.full_motion {
                    Some((id, m)) if *id == run_id => m.clone(),
                    _ => match simulated::full_motion(
                        &run.scene,
                        &run.lens_pose,
                        &run.params.rotation,
                    ) {
                        Ok(m) => {
                            let m = Arc::new(m);
                            self.full_motion = Some((run_id, m.clone()));
                            m
                        }
                        Err(e) => {
                            self.preview_error = Some(e);
                            return;
                        }
                    },
                };
                let end = match &run.end {
                    crate::simulation::run::RunEnd::Complete => String::new(),
                    crate::simulation::run::RunEnd::Cancelled { t_s } => {
                        format!(
                            " (cancelled at {:.1} ms: later frames hold its last pose)",
                            t_s * 1e3
                        )
                    }
                    crate::simulation::run::RunEnd::Failed { message } => {
                        format!(" (stopped: {message})")
                    }
                };
                PreviewInput::Motion(
                    motion,
                    SimSource::Full {
                        run_id,
                        reduced_dimension: run.reduced_dimension,
                        note: end,
                    },
                )
            }
        };
        let cache = self.cache.clone();
        let job = self.preview.get_or_insert_with(|| {
            let ctx = ctx.clone();
            LatestJob::new(
                "lab-preview",
                Arc::new(move || ctx.request_repaint()),
                move |r, job| preview_work(&cache, r, job),
            )
        });
        job.submit(PreviewRequest {
            scene: world.scene.clone(),
            sampling,
            input,
            asked: Instant::now(),
        });
    }

    fn poll_preview(&mut self) {
        let Some(job) = &mut self.preview else { return };
        while let Some((_, outcome)) = job.poll() {
            match outcome {
                JobOutcome::Done(PreviewResult {
                    traces: Ok(t),
                    asked,
                }) => {
                    self.last_latency_ms = Some(asked.elapsed().as_secs_f64() * 1e3);
                    self.preview_error = None;
                    self.shown = Some(t);
                }
                JobOutcome::Done(PreviewResult { traces: Err(e), .. }) | JobOutcome::Lost(e) => {
                    self.preview_error = Some(e);
                }
            }
        }
    }

    fn advance(&mut self, ctx: &egui::Context) {
        if !self.playing {
            return;
        }
        let Some((_, end)) = self.recorded.as_ref().and_then(Recorded::span_s) else {
            self.playing = false;
            return;
        };
        let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
        self.cursor_s += dt * self.speed;
        if self.cursor_s >= end {
            self.cursor_s = end;
            self.playing = false;
        }
        ctx.request_repaint();
    }

    /// Put the recorded frame, the simulated frame and the mesh at the cursor.
    fn sync(&mut self, ctx: &egui::Context, world: &mut LabWorld<'_>, commands: &mut Vec<Command>) {
        if let Some(rec) = &self.recorded
            && let Some(k) = rec.nearest_sample(self.cursor_s)
        {
            let frame = rec.frame_index[k];
            if world.experiment.frame_index() != frame {
                world.experiment.go_to_frame(frame);
            }
        }
        if let Some(sim) = &self.shown {
            let pose = sim.pose_at(self.cursor_s);
            self.sim_frame.request(ctx, &sim.scene, pose);
            if let SimSource::Full { .. } = sim.source {
                let t = sim.motion.t_stop_s + self.cursor_s + self.offset_s;
                if self.last_seek_s != Some(t) {
                    self.last_seek_s = Some(t);
                    commands.push(Command::Simulation(SimCommand::SeekTime(t)));
                }
            }
        }
    }

    // --- drawing ------------------------------------------------------------------

    /// The left panel: the guide, then Parameters | Fit | Diagnose.
    pub fn controls_ui(
        &mut self,
        ui: &mut egui::Ui,
        world: &LabWorld<'_>,
        commands: &mut Vec<Command>,
    ) {
        let guide_steps = guide::Progress {
            recording: self.recorded.is_some(),
            simulated: self.shown.is_some(),
            fitted: self.fit.has_result(),
            diagnosed: self.diagnose.result().is_some(),
        };
        if let Some(step) = self.guide.ui(ui, guide_steps) {
            self.panel = match step {
                guide::Step::Run | guide::Step::Compare => LabPanel::Parameters,
                guide::Step::Fit => LabPanel::Fit,
                guide::Step::Diagnose => LabPanel::Diagnose,
            };
        }
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.panel, LabPanel::Parameters, "Parameters");
            ui.selectable_value(&mut self.panel, LabPanel::Fit, "Fit");
            ui.selectable_value(&mut self.panel, LabPanel::Diagnose, "Diagnose");
        });
        ui.separator();
        egui::ScrollArea::vertical().show(ui, |ui| match self.panel {
            LabPanel::Parameters => self.parameters_ui(ui, world, commands),
            LabPanel::Fit => {
                let params = params::live_params(world.scene, &self.ranges(world.scene));
                self.fit.ensure_choices(&params);
                let inputs = FitInputs {
                    scene: world.scene,
                    target: self
                        .recorded
                        .as_ref()
                        .map(|r| r.target(world.scene.camera.exposure.si())),
                    fast: self.fast.as_ref().map(|f| f.model.clone()),
                    overrides: &self.settings.overrides,
                    fast_options: &self.settings.options,
                };
                self.fit.ui(ui, inputs, &mut self.offset_s, commands);
            }
            LabPanel::Diagnose => {
                let inputs = DiagnoseInputs {
                    scene: world.scene,
                    target: self
                        .recorded
                        .as_ref()
                        .map(|r| r.target(world.scene.camera.exposure.si())),
                    fast: self.fast.as_ref().map(|f| f.model.clone()),
                    overrides: &self.settings.overrides,
                };
                self.diagnose.ui(ui, inputs, commands);
            }
        });
    }

    fn parameters_ui(
        &mut self,
        ui: &mut egui::Ui,
        world: &LabWorld<'_>,
        commands: &mut Vec<Command>,
    ) {
        ui.heading("Fast model");
        let ctx = ui.ctx().clone();
        if let Some(p) = self.build.progress() {
            ui.horizontal(|ui| {
                ui.add(
                    egui::ProgressBar::new(p.fraction as f32)
                        .desired_width(170.0)
                        .text(format!("{} ({:.0} s)", p.stage, p.elapsed_secs)),
                );
                if ui
                    .add_enabled(
                        !self.build.is_cancelling(),
                        egui::Button::new("Cancel build"),
                    )
                    .clicked()
                {
                    self.cancel_build();
                }
            });
        } else {
            let label = if self.fast.is_some() {
                "Rebuild the fast model"
            } else {
                "Build the fast model"
            };
            if ui
                .button(label)
                .on_hover_text("one-time build of the fast parametric model of this scene over the box of the sliders (coarse preset; minutes, BENCHMARKS.md \"Fits\"); then every edit re-evaluates it in the background")
                .clicked()
            {
                self.start_build(world.scene, &ctx);
            }
        }
        match (&self.fast, &self.fast_error) {
            (_, Some(e)) => {
                ui.colored_label(ui.visuals().error_fg_color, format!("fast model: {e}"));
            }
            (Some(f), None) => {
                ui.label(format!(
                    "built in {:.1} s · dimension {}",
                    f.build_s,
                    f.model.parametric().dimension()
                ));
            }
            (None, None) => {
                ui.label(egui::RichText::new("not built yet").weak());
            }
        }
        ui.add_space(4.0);
        ui.heading("Full FE run");
        let progress = world.simulation.progress();
        ui.horizontal(|ui| {
            if let Some(p) = &progress {
                ui.add(
                    egui::ProgressBar::new(p.fraction as f32)
                        .desired_width(170.0)
                        .text(format!("t = {:.1} ms · {}", p.t_s * 1e3, p.stage)),
                );
                if ui
                    .add_enabled(!world.simulation.is_cancelling(), egui::Button::new("Cancel run"))
                    .clicked()
                {
                    commands.push(Command::Simulation(SimCommand::Cancel));
                }
            } else if ui
                .button("Run full FE model")
                .on_hover_text("the full finite-element run of the current scene on the shown mesh (progress and cancel); it replaces the fast preview and deforms the mesh")
                .clicked()
            {
                commands.push(Command::Simulation(SimCommand::Run));
            }
        });
        ui.add_space(4.0);
        ui.heading("Live parameters");
        let params = params::live_params(world.scene, &self.ranges(world.scene));
        if let Some((scene, change)) =
            params::sliders_ui(ui, world.scene, &params, &mut self.param_errors)
        {
            commands.push(Command::SetScene {
                scene: Box::new(scene),
                change: format!("{change} (lab)"),
            });
        }
        if let Some(ms) = self.last_latency_ms {
            ui.label(egui::RichText::new(format!("last preview {ms:.0} ms after its request")).weak())
                .on_hover_text("from the scene edit to the simulated trace on screen (fast model evaluation + exact optics)");
        }
    }

    /// The row of frames above the plots: recorded | simulated (the mesh is
    /// drawn by the app in the third column).
    pub fn recorded_frame_ui(
        &mut self,
        ui: &mut egui::Ui,
        experiment: &mut ExperimentView,
        height: f32,
    ) {
        ui.strong("Recorded frame").on_hover_text("the recording's frame at the cursor with the detector's spots and fitted P1/P4 circles");
        if experiment.recording_path().is_none() {
            ui.label("no recording open (File > Open recording…)");
            return;
        }
        experiment.frame_ui(ui, height);
    }

    pub fn simulated_frame_ui(&mut self, ui: &mut egui::Ui, height: f32) {
        ui.strong("Simulated frame").on_hover_text("the camera frame the core's renderer makes of the simulated pose at the same instant (exposure-averaged)");
        self.sim_frame.ui(ui, height);
    }

    /// The bottom panel: scrubber, Play, offset, which model, the plots.
    pub fn timeline_ui(&mut self, ui: &mut egui::Ui, world: &LabWorld<'_>) {
        ui.horizontal_wrapped(|ui| {
            let span = self.recorded.as_ref().and_then(Recorded::span_s);
            let (a, b) = span.unwrap_or((0.0, 0.0));
            let play = if self.playing { "Pause" } else { "Play" };
            if ui
                .add_enabled(span.is_some(), egui::Button::new(play))
                .on_hover_text("play recording and model together")
                .clicked()
            {
                self.playing = !self.playing;
                if self.playing && self.cursor_s >= b {
                    self.cursor_s = a;
                }
            }
            egui::ComboBox::from_id_salt("lab_speed")
                .width(64.0)
                .selected_text(format!("{}×", self.speed))
                .show_ui(ui, |ui| {
                    for s in SPEEDS {
                        ui.selectable_value(&mut self.speed, s, format!("{s}×"));
                    }
                })
                .response
                .on_hover_text("playback speed: simulated seconds per wall second");
            let mut ms = self.cursor_s * 1e3;
            ui.spacing_mut().slider_width = (ui.available_width() - 560.0).max(120.0);
            if ui
                .add_enabled(
                    span.is_some(),
                    egui::Slider::new(&mut ms, a * 1e3..=b * 1e3)
                        .text("t − t_stop")
                        .suffix(" ms"),
                )
                .on_hover_text("the instant shown by every frame and plot, on the stop axis")
                .changed()
            {
                self.playing = false;
                self.cursor_s = ms * 1e-3;
            }
            let mut offset_ms = self.offset_s * 1e3;
            ui.label("alignment δ").on_hover_text(
                "the model is sampled at t_stop,model + τ + δ: the fits' stop_offset_s (Fit > Apply sets it)",
            );
            if ui
                .add(egui::DragValue::new(&mut offset_ms).speed(0.05).suffix(" ms").range(-20.0..=20.0))
                .on_hover_text("alignment offset δ of the model against the recording's stop (ms)")
                .changed()
            {
                self.offset_s = offset_ms * 1e-3;
            }
        });
        ui.horizontal_wrapped(|ui| {
            match &self.shown {
                Some(s) => {
                    let stale = s.scene != *world.scene;
                    let text = format!(
                        "shown: {}{}",
                        s.source.label(),
                        if stale {
                            " — of an earlier scene, updating…"
                        } else {
                            ""
                        }
                    );
                    ui.label(egui::RichText::new(text).strong().color(match s.source {
                        SimSource::Fast { .. } => egui::Color32::from_rgb(190, 110, 0),
                        SimSource::Full { .. } => egui::Color32::from_rgb(30, 140, 60),
                    }));
                }
                None => {
                    ui.label(egui::RichText::new("no simulated trace").weak());
                }
            }
            if self.is_previewing() {
                ui.spinner();
            }
            if let Some(e) = &self.preview_error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            if let Some(r) = &self.recorded
                && let Some(n) = &r.note
            {
                ui.colored_label(egui::Color32::from_rgb(190, 110, 0), n);
            }
            if world.experiment.is_analyzing() {
                ui.spinner();
                ui.label("analysing the recording…");
            }
        });
        let mut save_png = false;
        ui.horizontal(|ui| {
            save_png = ui
                .button("Save plots as PNG")
                .on_hover_text("the plots below as a PNG file (the path beside)")
                .clicked();
            ui.add(egui::TextEdit::singleline(&mut self.png_path).desired_width(260.0));
            outcome::outcome_label(ui, "PNG", self.png_message().as_ref());
        });
        let mut save_svg = false;
        ui.horizontal(|ui| {
            save_svg = ui
                .button("Save plots as SVG")
                .on_hover_text(
                    "the time axis's plots (Δx ± σ, P1, residual, the phases) as vector graphics (the path beside)",
                )
                .clicked();
            ui.add(egui::TextEdit::singleline(&mut self.svg_path).desired_width(260.0));
            outcome::outcome_label(ui, "SVG", self.svg_message.as_ref());
        });
        let shades = match &self.shown {
            Some(s) => timeline::phase_shades(&s.scene, s),
            None => Vec::new(),
        };
        let fitted = self.fit.fitted_trace();
        let data = timeline::TimelineData {
            recorded: self.recorded.as_ref(),
            sim: self.shown.as_ref(),
            fitted: fitted.as_ref(),
            shades: &shades,
            cursor_s: self.cursor_s,
        };
        if save_svg {
            let path = std::path::PathBuf::from(self.svg_path.trim());
            let svg = timeline::timeline_svg(&data);
            self.svg_message = Some(
                overshoot_core::atomic_io::write_atomic(&path, svg.as_bytes())
                    .map(|()| format!("wrote {}", path.display()))
                    .map_err(|e| e.to_string()),
            );
        }
        let height = ui.available_height().max(160.0);
        let top = ui.cursor().min;
        let picked = timeline::plots_ui(ui, &data, height);
        let plots_rect = egui::Rect::from_min_max(top, ui.min_rect().max);
        if save_png {
            let path = std::path::PathBuf::from(self.png_path.trim());
            plot_png::request(ui.ctx(), plots_rect, path, self.png_message.clone());
        }
        if let Some(t) = picked {
            self.playing = false;
            if let Some((a, b)) = self.recorded.as_ref().and_then(Recorded::span_s) {
                self.cursor_s = t.clamp(a, b);
            }
        }
    }
}
