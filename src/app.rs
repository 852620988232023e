//! The app: its state, the frame layout and the one place commands are applied.
//!
//! Layout (the slots marked "later" stay absent until their stage exists, so
//! nothing fake is ever shown):
//!
//! ```text
//! ┌ menu bar ───────────────────────────────────────────────┐
//! │ scene editor │ mesh view (wgpu)          │ Optics |        │
//! │ (left)       │                           │ Experiment tabs │
//! │              ├───────────────────────────┤ (right)         │
//! │              │ simulation timeline       │                 │
//! ├ status bar ──┴───────────────────────────┴─────────────────┤
//! ```
//!
//! The timeline is added after the side panels, so it spans only the width
//! of the mesh view (a right panel must be added before it).

use crate::command::Command;
use crate::experiment_view::ExperimentView;
use crate::file_dialog::{DialogPurpose, FileDialogs};
use crate::lab::{LabView, LabWorld};
use crate::mesh_source::MeshProduct;
use crate::mesh_view::{self, MeshView, MeshViewSettings, ViewStatus};
use crate::optics_view::{FollowedPose, OpticsView};
use crate::panels::menu_bar::MenuInfo;
use crate::panels::status_bar::StatusInfo;
use crate::panels::{MenuBar, Message, SceneEditor, StatusBar};
use crate::recent::RecentFiles;
use crate::remesh::{RemeshWorker, WorkerEvent};
use crate::simulation::{RunInputs, Simulation};
use overshoot_core::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::Arc;

mod recovery;

/// How the app starts.
#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// Open this scene instead of the built-in porcine eye.
    pub scene_path: Option<PathBuf>,
    /// Leave wall-clock timings out of the status texts, so image snapshots
    /// do not depend on the machine's speed.
    pub hide_timings: bool,
    /// Start in this workspace (`None`: the lab when a recording is open,
    /// else the model workspace).
    pub workspace: Option<Workspace>,
    /// How the lab builds its fast model (`None`: the defaults, coarse
    /// preset; tests give a tiny model).
    pub lab: Option<crate::lab::fast_model::FastModelSettings>,
    /// Autosave into this folder and offer to restore what a crash left
    /// there (`None`: no autosave; `main` gives `recovery::file::default_dir`).
    pub recovery_dir: Option<PathBuf>,
    /// Test-only hooks (`recovery::test_hooks`); off by default.
    pub test_hooks: crate::recovery::TestHooks,
}

impl AppOptions {
    /// The defaults, starting in the model workspace (scene editor, mesh,
    /// timeline, Optics | Experiment tabs) whether or not a recording is open.
    pub fn model_workspace() -> Self {
        Self {
            workspace: Some(Workspace::Model),
            ..Self::default()
        }
    }
}

/// The app's workspaces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Workspace {
    /// Model and recording side by side (`lab`): the default once a
    /// recording is open.
    #[default]
    Lab,
    /// The scene editor, the mesh view with the simulation timeline, and
    /// the Optics | Experiment tabs.
    Model,
}

/// Scene edits kept for Undo.
const UNDO_DEPTH: usize = 100;

const VIEW_SETTINGS_KEY: &str = "overshoot.mesh_view";

/// The tabs of the right panel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LabTab {
    /// Ray diagram and rendered Purkinje image of a pose.
    #[default]
    Optics,
    /// The recording player, its analysis and trace.
    Experiment,
}

/// The Overshoot desktop app.
pub struct OvershootApp {
    scene: Scene,
    scene_path: Option<PathBuf>,
    /// The scene differs from its file (or was never saved).
    dirty: bool,

    menu: MenuBar,
    editor: SceneEditor,
    status: StatusBar,
    mesh_view: MeshView,
    lab_tab: LabTab,
    optics_view: OpticsView,
    experiment_view: ExperimentView,

    worker: RemeshWorker,
    mesh: Option<Arc<MeshProduct>>,
    /// Changes whenever `mesh` is replaced.
    mesh_generation: u64,
    /// The shown mesh is of the current scene (false after a cancelled or failed remesh).
    mesh_is_current: bool,
    mesh_error: Option<String>,
    /// Start a remesh on the next frame (the first frame has the egui context).
    remesh_requested: bool,

    recent: RecentFiles,
    dialogs: FileDialogs,
    commands: Vec<Command>,
    window_title: String,
    hide_timings: bool,
    /// A command that would drop unsaved edits, waiting for the user's answer.
    confirm_discard: Option<Command>,
    /// The simulation: its worker, the last run, the timeline.
    simulation: Simulation,
    workspace: Workspace,
    lab: LabView,
    /// Earlier scenes, newest last, with what changed (Edit > Undo).
    undo: Vec<(Scene, bool, String)>,
    /// Autosave and the restore offer (`app/recovery.rs`).
    recovery: recovery::Recovery,
}

impl OvershootApp {
    /// The app as eframe creates it: GPU pipelines from the creation context,
    /// recent files and view settings from its storage.
    pub fn new(cc: &eframe::CreationContext<'_>, options: AppOptions) -> Self {
        Self::with_render_state(cc.wgpu_render_state.as_ref(), cc.storage, options)
    }

    /// The app with an explicit render state and storage (tests use this with
    /// the kittest wgpu renderer's state). Without a render state the mesh
    /// view says so instead of drawing.
    pub fn with_render_state(
        render_state: Option<&egui_wgpu::RenderState>,
        storage: Option<&dyn eframe::Storage>,
        options: AppOptions,
    ) -> Self {
        if let Some(rs) = render_state {
            mesh_view::gpu::register(rs);
        }
        let settings: MeshViewSettings = storage
            .and_then(|s| eframe::get_value(s, VIEW_SETTINGS_KEY))
            .unwrap_or_default();
        let mut app = Self {
            scene: Scene::porcine_default(),
            scene_path: None,
            dirty: false,
            menu: MenuBar,
            editor: SceneEditor::default(),
            status: StatusBar::default(),
            mesh_view: MeshView::new(settings, render_state.is_some()),
            lab_tab: LabTab::default(),
            optics_view: OpticsView::default(),
            experiment_view: ExperimentView::with_default_recording(),
            worker: RemeshWorker::default(),
            mesh: None,
            mesh_generation: 0,
            mesh_is_current: false,
            mesh_error: None,
            remesh_requested: true,
            recent: RecentFiles::load(storage),
            dialogs: FileDialogs::default(),
            commands: Vec::new(),
            window_title: String::new(),
            hide_timings: options.hide_timings,
            confirm_discard: None,
            simulation: Simulation::default(),
            workspace: Workspace::Model,
            lab: LabView::new(options.lab.clone().unwrap_or_default()),
            undo: Vec::new(),
            recovery: recovery::Recovery::default(),
        };
        let (recovery, problem) = recovery::Recovery::start(
            options.recovery_dir.clone(),
            options.test_hooks.clone(),
            app.experiment_view.recording_path().map(Path::to_path_buf),
        );
        app.recovery = recovery;
        if problem.is_some() {
            app.status.message = problem;
        }
        app.workspace =
            options
                .workspace
                .unwrap_or(if app.experiment_view.recording_path().is_some() {
                    Workspace::Lab
                } else {
                    Workspace::Model
                });
        if let Some(path) = options.scene_path {
            app.commands.push(Command::OpenScene(path));
        }
        app
    }

    // --- read access, for tests and screenshots -------------------------

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn scene_path(&self) -> Option<&Path> {
        self.scene_path.as_deref()
    }

    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// The mesh shown, once one has been built.
    pub fn mesh(&self) -> Option<&MeshProduct> {
        self.mesh.as_deref()
    }

    /// A counter that changes whenever the shown mesh is replaced.
    pub fn mesh_generation(&self) -> u64 {
        self.mesh_generation
    }

    /// Whether the shown mesh belongs to the current scene.
    pub fn mesh_is_current(&self) -> bool {
        self.mesh_is_current
    }

    pub fn is_remeshing(&self) -> bool {
        self.worker.is_busy() || self.remesh_requested
    }

    /// The message next to field `key` (a dotted scene key) if its value was refused.
    pub fn field_error(&self, key: &str) -> Option<&str> {
        self.editor.error(key)
    }

    /// The status bar message.
    pub fn message(&self) -> Option<&Message> {
        self.status.message.as_ref()
    }

    pub fn recent_files(&self) -> &RecentFiles {
        &self.recent
    }

    pub fn mesh_view_mut(&mut self) -> &mut MeshView {
        &mut self.mesh_view
    }

    /// The simulation state (last run, timeline cursor, worker).
    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }

    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.simulation
    }

    /// The simulated pose (lens tilt and decentration, globe angle relative
    /// to the camera) of the frame under the timeline cursor, in the optics'
    /// convention (`simulation::pose` converts the signs), when the stored run
    /// belongs to the current scene and mesh.
    pub fn current_simulated_pose(&self) -> Option<overshoot_core::optics::EyePose> {
        if self.simulation_is_stale() {
            return None;
        }
        self.simulation.eye_pose_at_cursor()
    }

    /// The stored simulation is of an earlier scene or mesh.
    fn simulation_is_stale(&self) -> bool {
        self.simulation.is_stale(&self.scene, self.mesh_generation)
    }

    /// What a simulation run starts from: the scene and mesh shown now.
    fn run_inputs(&self) -> RunInputs {
        RunInputs {
            scene: self.scene.clone(),
            scene_dir: self
                .scene_path
                .as_deref()
                .and_then(Path::parent)
                .map(Path::to_path_buf),
            mesh: self.mesh.clone(),
            mesh_generation: self.mesh_generation,
            mesh_is_current: self.mesh_is_current && !self.is_remeshing(),
        }
    }

    pub fn workspace(&self) -> Workspace {
        self.workspace
    }

    pub fn set_workspace(&mut self, workspace: Workspace) {
        self.workspace = workspace;
    }

    pub fn lab(&self) -> &LabView {
        &self.lab
    }

    pub fn lab_mut(&mut self) -> &mut LabView {
        &mut self.lab
    }

    /// How many scene edits Undo can take back.
    pub fn undo_depth(&self) -> usize {
        self.undo.len()
    }

    pub fn lab_tab(&self) -> LabTab {
        self.lab_tab
    }

    pub fn set_lab_tab(&mut self, tab: LabTab) {
        self.lab_tab = tab;
    }

    pub fn optics_view(&self) -> &OpticsView {
        &self.optics_view
    }

    pub fn optics_view_mut(&mut self) -> &mut OpticsView {
        &mut self.optics_view
    }

    pub fn experiment_view(&self) -> &ExperimentView {
        &self.experiment_view
    }

    pub fn experiment_view_mut(&mut self) -> &mut ExperimentView {
        &mut self.experiment_view
    }

    /// The simulated pose the Optics tab can follow: the frame under the
    /// timeline cursor (None when there is no run of this scene and mesh).
    fn followed_pose(&self) -> Option<FollowedPose> {
        let t_s = self.simulation.pose_at_cursor().map(|p| p.t_s);
        let pose = self.current_simulated_pose()?;
        Some(FollowedPose { pose, t_s })
    }

    /// Queue a command as if a panel had sent it (applied at the end of the next frame).
    pub fn submit(&mut self, command: Command) {
        self.commands.push(command);
    }

    // --- the frame -------------------------------------------------------

    /// Run one frame of the whole app inside `ui` (the root ui of the window).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.poll_background(&ctx);
        self.shortcuts(ui);
        self.simulation.shortcuts(ui, &mut self.commands);
        self.simulation.advance(&ctx);

        if self.workspace == Workspace::Lab {
            let sim_stale = self.simulation_is_stale();
            let mut world = LabWorld {
                scene: &self.scene,
                experiment: &mut self.experiment_view,
                simulation: &self.simulation,
                sim_stale,
            };
            self.lab.tick(&ctx, &mut world, &mut self.commands);
        }

        let remeshing = self.worker.progress();
        egui::Panel::top("menu_bar").show(ui, |ui| {
            self.menu.ui(
                ui,
                MenuInfo {
                    recent: self.recent.paths(),
                    dialog_open: self.dialogs.is_open() || self.experiment_view.is_dialog_open(),
                    remeshing: remeshing.is_some(),
                    simulating: self.simulation.is_running(),
                },
                &mut self.commands,
            );
        });
        egui::Panel::bottom("status_bar").show(ui, |ui| {
            self.status.ui(
                ui,
                StatusInfo {
                    mesh: self
                        .mesh
                        .as_deref()
                        .map(|m| (&m.summary, (!self.hide_timings).then_some(m.seconds))),
                    remeshing: remeshing.clone(),
                    cancelling: self.worker.is_cancelling(),
                    scene_path: self.scene_path.as_deref(),
                    dirty: self.dirty,
                },
                &mut self.commands,
            );
        });
        egui::Panel::top("workspace_bar").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.label("Workspace:");
                ui.selectable_value(&mut self.workspace, Workspace::Lab, "Lab")
                    .on_hover_text("model and recording side by side on one time axis; live parameters, fit, diagnose");
                ui.selectable_value(&mut self.workspace, Workspace::Model, "Model")
                    .on_hover_text("scene editor, mesh view and simulation timeline, Optics and Experiment tabs");
                ui.separator();
                if ui
                    .add_enabled(!self.undo.is_empty(), egui::Button::new("Undo"))
                    .on_hover_text(match self.undo.last() {
                        Some((_, _, change)) => format!("undo: {change} (Ctrl+Z)"),
                        None => "nothing to undo".to_string(),
                    })
                    .clicked()
                {
                    self.commands.push(Command::UndoScene);
                }
            });
        });
        if self.workspace == Workspace::Lab {
            self.lab_layout(ui, remeshing);
        } else {
            self.model_layout(ui, remeshing);
        }

        self.discard_dialog(&ctx);
        self.recovery_ui(&ctx);

        let commands = std::mem::take(&mut self.commands);
        for command in commands {
            self.apply(command, &ctx);
        }
        if self.remesh_requested {
            self.remesh_requested = false;
            self.start_remesh(&ctx);
        }
        self.update_title(&ctx);
        self.autosave_tick(&ctx);
    }

    /// The lab workspace: controls left, frames and mesh above, the time axis below.
    fn lab_layout(&mut self, ui: &mut egui::Ui, remeshing: Option<crate::worker::JobProgress>) {
        let sim_stale = self.simulation_is_stale();
        egui::Panel::left("lab_controls")
            .resizable(true)
            .default_size(390.0)
            .min_size(300.0)
            .show(ui, |ui| {
                let world = LabWorld {
                    scene: &self.scene,
                    experiment: &mut self.experiment_view,
                    simulation: &self.simulation,
                    sim_stale,
                };
                self.lab.controls_ui(ui, &world, &mut self.commands);
            });
        egui::Panel::bottom("lab_timeline")
            .resizable(true)
            .default_size(430.0)
            .min_size(200.0)
            .show(ui, |ui| {
                let world = LabWorld {
                    scene: &self.scene,
                    experiment: &mut self.experiment_view,
                    simulation: &self.simulation,
                    sim_stale,
                };
                self.lab.timeline_ui(ui, &world);
            });
        if self.mesh_view.settings.color_mode == crate::command::ColorMode::VonMises && !sim_stale {
            self.simulation.prepare_von_mises();
        }
        egui::CentralPanel::default_margins().show(ui, |ui| {
            let height = (ui.available_height() - 40.0).max(120.0);
            ui.columns(3, |cols| {
                self.lab
                    .recorded_frame_ui(&mut cols[0], &mut self.experiment_view, height);
                self.lab.simulated_frame_ui(&mut cols[1], height);
                cols[2].strong("Deformed mesh").on_hover_text(
                    "the full FE run's stored frame nearest to the cursor; the fast model gives the lens pose only",
                );
                self.mesh_view_ui(&mut cols[2], remeshing, sim_stale);
            });
        });
    }

    /// The mesh view with the simulation's cursor frame.
    fn mesh_view_ui(
        &mut self,
        ui: &mut egui::Ui,
        remeshing: Option<crate::worker::JobProgress>,
        sim_stale: bool,
    ) {
        let stale = (!self.mesh_is_current && remeshing.is_none() && self.mesh.is_some())
            .then_some("the mesh is of an earlier scene (Mesh > Remesh now)");
        let (field, simulation_note) = match self.simulation.field_state(sim_stale) {
            Ok(field) => (Some(field), None),
            Err(why) => (None, Some(why)),
        };
        self.mesh_view.ui(
            ui,
            self.mesh.as_deref().map(|m| (m, self.mesh_generation)),
            field,
            ViewStatus {
                remeshing,
                error: self.mesh_error.as_deref().or(stale),
                simulation_note,
            },
        );
    }

    /// The model workspace (the layout in the module doc).
    fn model_layout(&mut self, ui: &mut egui::Ui, remeshing: Option<crate::worker::JobProgress>) {
        let followed = self.followed_pose();
        egui::Panel::right("lab_panel")
            .resizable(true)
            .default_size(520.0)
            .min_size(360.0)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.lab_tab, LabTab::Optics, "Optics");
                    ui.selectable_value(&mut self.lab_tab, LabTab::Experiment, "Experiment");
                });
                ui.separator();
                match self.lab_tab {
                    LabTab::Optics => self.optics_view.ui(ui, &self.scene, followed),
                    LabTab::Experiment => self.experiment_view.ui(ui),
                }
            });
        egui::Panel::left("scene_editor")
            .resizable(true)
            .default_size(350.0)
            .min_size(260.0)
            .show(ui, |ui| self.editor.ui(ui, &self.scene, &mut self.commands));
        let sim_stale = self.simulation_is_stale();
        let can_run = self.mesh.is_some() && self.mesh_is_current && !self.is_remeshing();
        egui::Panel::bottom("simulation_timeline")
            .resizable(true)
            .default_size(250.0)
            .min_size(120.0)
            .show(ui, |ui| {
                self.simulation
                    .timeline_ui(ui, sim_stale, can_run, &mut self.commands);
            });
        if self.mesh_view.settings.color_mode == crate::command::ColorMode::VonMises && !sim_stale {
            self.simulation.prepare_von_mises();
        }
        egui::CentralPanel::default_margins().show(ui, |ui| {
            self.mesh_view_ui(ui, remeshing, sim_stale);
        });
    }

    /// Whether the "discard unsaved changes?" question is on screen.
    pub fn is_asking_to_discard(&self) -> bool {
        self.confirm_discard.is_some()
    }

    /// Ask before a command drops unsaved edits.
    fn discard_dialog(&mut self, ctx: &egui::Context) {
        let Some(pending) = &self.confirm_discard else {
            return;
        };
        let mut answer = None;
        let modal = egui::Modal::new(egui::Id::unique("confirm_discard")).show(ctx, |ui| {
            ui.set_max_width(360.0);
            ui.heading("Discard unsaved changes?");
            ui.label("The scene has edits that are not saved. Save them first (File > Save), or discard them.");
            ui.add_space(6.0);
            ui.horizontal(|ui| {
                if ui.button("Discard changes").clicked() {
                    answer = Some(true);
                }
                if ui.button("Keep editing").clicked() {
                    answer = Some(false);
                }
            });
        });
        if modal.should_close() && answer.is_none() {
            answer = Some(false);
        }
        match answer {
            Some(true) => self
                .commands
                .push(Command::DiscardChangesAnd(Box::new(pending.clone()))),
            Some(false) => self.commands.push(Command::KeepEditing),
            None => {}
        }
    }

    fn shortcuts(&mut self, ui: &mut egui::Ui) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let open = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
        let save = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
        let undo = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
        if ui.input_mut(|i| i.consume_shortcut(&undo)) {
            self.commands.push(Command::UndoScene);
        }
        if ui.input_mut(|i| i.consume_shortcut(&open)) {
            self.commands.push(Command::OpenSceneDialog);
        }
        if ui.input_mut(|i| i.consume_shortcut(&save)) {
            self.commands.push(Command::SaveScene);
        }
    }

    /// Take in what the worker and the dialogs have finished.
    fn poll_background(&mut self, ctx: &egui::Context) {
        if let Some(event) = self.worker.poll() {
            match event {
                WorkerEvent::Finished(product) => {
                    let time = if self.hide_timings {
                        String::new()
                    } else {
                        format!(" in {:.2} s", product.seconds)
                    };
                    self.status.message = Some(Message::info(format!(
                        "meshed: {} elements{time}",
                        product.summary.elements
                    )));
                    self.mesh = Some(Arc::from(product));
                    self.mesh_generation += 1;
                    self.mesh_is_current = true;
                    self.mesh_error = None;
                }
                WorkerEvent::Failed(message) => {
                    self.status.message = Some(Message::error(format!("remesh failed: {message}")));
                    self.mesh_error = Some(message);
                    self.mesh_is_current = false;
                }
                WorkerEvent::Cancelled => {
                    self.status.message =
                        Some(Message::info("remesh cancelled; the last mesh stays"));
                    self.mesh_is_current = false;
                }
            }
        }
        if let Some(message) = self.simulation.poll() {
            self.status.message = Some(message);
        }
        if let Some(answer) = self.dialogs.poll() {
            match (answer.purpose, answer.path) {
                (DialogPurpose::OpenScene, Some(path)) => {
                    self.commands.push(Command::OpenScene(path))
                }
                (DialogPurpose::SaveSceneAs, Some(path)) => {
                    self.commands.push(Command::SaveSceneTo(path));
                }
                (DialogPurpose::OpenFeatures, Some(path)) => {
                    self.commands.push(Command::OpenFeatures(path));
                }
                (_, None) => {} // dismissed: nothing to do
            }
        }
        if self.worker.is_busy() || self.simulation.is_running() {
            // Keep the elapsed time ticking even when the core reports rarely.
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    fn start_remesh(&mut self, ctx: &egui::Context) {
        let ctx = ctx.clone();
        let scene_dir = self
            .scene_path
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf);
        self.worker
            .start(self.scene.clone(), scene_dir, move || ctx.request_repaint());
    }

    fn dialog_directory(&self) -> Option<PathBuf> {
        self.scene_path
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf)
            .or_else(|| std::env::current_dir().ok())
    }

    /// Apply one command: the only place app state changes. Commands that
    /// would drop unsaved edits wait for the user's answer first.
    fn apply(&mut self, command: Command, ctx: &egui::Context) {
        if self.dirty && matches!(command, Command::NewDefaultScene | Command::OpenScene(_)) {
            self.confirm_discard = Some(command);
            return;
        }
        self.apply_confirmed(command, ctx);
    }

    fn apply_confirmed(&mut self, command: Command, ctx: &egui::Context) {
        let repaint = {
            let ctx = ctx.clone();
            move || ctx.request_repaint()
        };
        match command {
            Command::SetScene { scene, change } => {
                let previous = std::mem::replace(&mut self.scene, *scene);
                self.undo.push((previous, self.dirty, change.clone()));
                if self.undo.len() > UNDO_DEPTH {
                    self.undo.remove(0);
                }
                self.dirty = true;
                self.recovery.scene_edits += 1;
                self.status.message = Some(Message::info(format!("{change}; remeshing")));
                self.remesh_requested = true;
            }
            Command::NewDefaultScene => {
                self.undo.clear();
                self.scene = Scene::porcine_default();
                self.scene_path = None;
                self.dirty = false;
                self.recovery.scene_edits += 1;
                self.editor.reset();
                self.mesh_view.fit();
                self.remesh_requested = true;
                self.status.message = Some(Message::info("new scene: the porcine default"));
            }
            Command::OpenSceneDialog => {
                self.dialogs.open(
                    DialogPurpose::OpenScene,
                    self.dialog_directory(),
                    None,
                    repaint,
                );
            }
            Command::OpenScene(path) => match Scene::load(&path) {
                Ok(scene) => {
                    self.undo.clear();
                    self.scene = scene;
                    self.dirty = false;
                    self.recovery.scene_edits += 1;
                    self.recent.push(&path);
                    self.status.message = Some(Message::info(format!("opened {}", path.display())));
                    self.scene_path = Some(path);
                    self.editor.reset();
                    self.mesh_view.fit();
                    self.remesh_requested = true;
                }
                Err(error) => {
                    // The current scene stays; the message names file, line and field.
                    if !path.exists() {
                        self.recent.remove(&path);
                    }
                    self.status.message = Some(Message::error(format!("cannot open: {error}")));
                }
            },
            Command::SaveScene => match self.scene_path.clone() {
                Some(path) => self.apply(Command::SaveSceneTo(path), ctx),
                None => self.apply(Command::SaveSceneAsDialog, ctx),
            },
            Command::SaveSceneAsDialog => {
                let name = self
                    .scene_path
                    .as_deref()
                    .and_then(Path::file_name)
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "scene.toml".to_string());
                self.dialogs.open(
                    DialogPurpose::SaveSceneAs,
                    self.dialog_directory(),
                    Some(name),
                    repaint,
                );
            }
            Command::SaveSceneTo(mut path) => {
                if path.extension().is_none() {
                    path.set_extension("toml");
                }
                match self.scene.save(&path) {
                    Ok(()) => {
                        self.dirty = false;
                        self.recent.push(&path);
                        self.status.message =
                            Some(Message::info(format!("saved {}", path.display())));
                        self.scene_path = Some(path);
                    }
                    Err(error) => self.status.message = Some(Message::error(error.to_string())),
                }
            }
            Command::ClearRecentFiles => self.recent.clear(),
            Command::Remesh => self.remesh_requested = true,
            Command::CancelRemesh => {
                self.remesh_requested = false;
                self.worker.cancel();
            }
            Command::DismissMessage => self.status.message = None,
            Command::DiscardChangesAnd(command) => {
                self.confirm_discard = None;
                self.apply_confirmed(*command, ctx);
            }
            Command::KeepEditing => self.confirm_discard = None,
            Command::UndoScene => match self.undo.pop() {
                Some((scene, dirty, change)) => {
                    self.scene = scene;
                    self.dirty = dirty;
                    self.recovery.scene_edits += 1;
                    self.editor.reset();
                    self.remesh_requested = true;
                    self.status.message = Some(Message::info(format!("undone: {change}")));
                }
                None => self.status.message = Some(Message::info("nothing to undo")),
            },
            Command::Simulation(command) => {
                // Only Run uses the inputs; making them is two clones (scene, Arc).
                let inputs = self.run_inputs();
                if let Some(message) = self.simulation.apply(command, inputs, ctx) {
                    self.status.message = Some(message);
                }
            }
            Command::OpenRecordingDialog(kind) => {
                self.lab_tab = LabTab::Experiment;
                self.experiment_view.open_dialog(kind, ctx);
            }
            Command::OpenRecording(path) => {
                self.lab_tab = LabTab::Experiment;
                self.experiment_view.open(&path);
            }
            Command::AnswerRecovery(answer) => self.answer_recovery_offer(answer, ctx),
            Command::DismissRecoveryNotice => self.dismiss_recovery_notice(),
            Command::OpenFeaturesDialog => {
                let directory = crate::lab::features_target::bundled_table2()
                    .parent()
                    .filter(|d| d.is_dir())
                    .map(Path::to_path_buf)
                    .or_else(|| self.dialog_directory());
                self.dialogs
                    .open(DialogPurpose::OpenFeatures, directory, None, repaint);
            }
            Command::OpenFeatures(path) => self.lab.fit.features.load(&path),
        }
    }

    fn update_title(&mut self, ctx: &egui::Context) {
        let file = self
            .scene_path
            .as_deref()
            .and_then(Path::file_name)
            .map(|n| format!(" ({})", n.to_string_lossy()))
            .unwrap_or_default();
        let dirty = if self.dirty { " *" } else { "" };
        let title = format!("Overshoot — {}{file}{dirty}", self.scene.name);
        if title != self.window_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.window_title = title;
        }
    }
}

impl eframe::App for OvershootApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.recent.store(storage);
        eframe::set_value(storage, VIEW_SETTINGS_KEY, &self.mesh_view.settings);
    }

    fn on_exit(&mut self) {
        self.recovery_on_exit();
    }
}
