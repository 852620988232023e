//! The simulation in the app: Run / Cancel, the stored frames of the last
//! run, the timeline cursor and playback, and the data the mesh view needs
//! to draw the deformed mesh.
//!
//! - [`run`]: the FSI run on a worker thread (progress, cancel, partial
//!   results of cancelled or diverged runs).
//! - [`frames`]: field frames in f32 under a memory budget (decimated).
//! - [`phases`]: rotation phases for shading the plots.
//! - [`pose`]: the lens pose at the cursor, the eq. 4 proxy, and the
//!   conversion to the optics' `EyePose` (signs).
//! - [`timeline`]: the bottom panel (run controls, scrubber, lens-pose plots).
//!
//! A result belongs to the scene and the mesh it was run on: it is *stale*
//! as soon as the scene differs from the one stored with the run or the
//! mesh was replaced. A stale result keeps its plots (labelled stale) but is
//! never drawn on the mesh view, so a result is never mixed with another
//! scene. The simulated time can be shortened for quick runs (the "end at"
//! field; empty = the scene's rotation + settling).

pub mod frames;
pub mod phases;
pub mod pose;
pub mod run;
pub mod timeline;

use crate::command::Command;
use crate::mesh_source::MeshProduct;
use crate::mesh_view::FieldState;
use crate::panels::Message;
use overshoot_core::optics::EyePose;
use overshoot_core::scene::Scene;
pub use pose::SimPose;
use run::{RunEnd, RunRequest, SimEvent, SimRun, SimWorker};
use std::path::PathBuf;
use std::sync::Arc;
pub use timeline::TimelinePanel;

/// What panels can ask of the simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum SimCommand {
    /// Run the current scene on the current mesh (cancels a running job).
    Run,
    Cancel,
    /// Put the cursor on stored frame `index` (clamped).
    Seek(usize),
    /// Move the cursor by this many frames.
    Step(i64),
    /// Put the cursor on the stored frame nearest to `t_s`.
    SeekTime(f64),
    SetPlaying(bool),
}

/// What a run starts from: the scene and mesh the app shows now.
pub struct RunInputs {
    pub scene: Scene,
    /// Resolves files the scene names (a measured rotation CSV).
    pub scene_dir: Option<PathBuf>,
    pub mesh: Option<Arc<MeshProduct>>,
    pub mesh_generation: u64,
    /// The mesh belongs to the scene and no remesh is pending.
    pub mesh_is_current: bool,
}

/// Per-element von Mises stress of one stored frame (Pa), cached.
struct StressCache {
    run_id: u64,
    frame: usize,
    von_mises_pa: Result<Vec<f32>, String>,
}

/// Everything about the simulation the app keeps (one field of the app).
pub struct Simulation {
    worker: SimWorker,
    run: Option<Arc<SimRun>>,
    /// Counts delivered runs (identifies cached data and GPU uploads).
    run_id: u64,
    cursor: usize,
    playing: bool,
    /// Simulated time of the play head (s), between frames while playing.
    play_head_s: f64,
    pub panel: TimelinePanel,
    stress: Option<StressCache>,
    budget_bytes: usize,
}

impl Default for Simulation {
    fn default() -> Self {
        Self {
            worker: SimWorker::default(),
            run: None,
            run_id: 0,
            cursor: 0,
            playing: false,
            play_head_s: 0.0,
            panel: TimelinePanel::default(),
            stress: None,
            budget_bytes: frames::DEFAULT_BUDGET_BYTES,
        }
    }
}

impl Simulation {
    // --- read access --------------------------------------------------

    /// The last delivered run (possibly stale, cancelled or diverged).
    pub fn run(&self) -> Option<&SimRun> {
        self.run.as_deref()
    }

    /// A counter that changes whenever a run is delivered.
    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    pub fn is_running(&self) -> bool {
        self.worker.is_busy()
    }

    pub fn progress(&self) -> Option<run::RunProgress> {
        self.worker.progress()
    }

    pub fn is_cancelling(&self) -> bool {
        self.worker.is_cancelling()
    }

    /// Index of the stored frame under the cursor.
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Whether the stored run is of another scene or mesh than the one
    /// shown (`scene`, meshed as `mesh_generation`).
    pub fn is_stale(&self, scene: &Scene, mesh_generation: u64) -> bool {
        self.run
            .as_ref()
            .is_some_and(|r| r.mesh_generation != mesh_generation || r.scene != *scene)
    }

    /// The frame under the cursor of the run, if there is one.
    pub fn cursor_frame(&self) -> Option<&frames::StoredFrame> {
        self.run.as_ref()?.frames.get(self.cursor)
    }

    /// The lens pose at the cursor frame (from the solver's pose record,
    /// which has one entry per solver output; `None` without a lens region).
    pub fn pose_at_cursor(&self) -> Option<SimPose> {
        let run = self.run.as_ref()?;
        let frame = run.frames.get(self.cursor)?;
        let pose = run
            .lens_pose
            .get(frame.output_index)
            .filter(|p| (p.t_s - frame.t_s).abs() < 1e-12)?;
        Some(SimPose {
            t_s: frame.t_s,
            dec_mm: pose.dec_mm,
            tilt_deg: pose.tilt_deg,
            globe_angle_deg: frame.globe_angle_rad.to_degrees(),
        })
    }

    /// The cursor frame's pose as the optics' [`EyePose`] (signs converted,
    /// globe angle relative to the camera; see [`pose`]).
    pub fn eye_pose_at_cursor(&self) -> Option<EyePose> {
        let run = self.run.as_ref()?;
        let total = pose::total_rotation_rad(&run.params.rotation, run.planned_end_s());
        Some(self.pose_at_cursor()?.to_eye_pose(total))
    }

    /// Compute the von Mises stress (Pa) per element of the cursor frame
    /// with `fsi::stress`, unless it is cached already.
    pub fn prepare_von_mises(&mut self) {
        let Some(run) = self.run.as_ref() else {
            return;
        };
        let fresh = self
            .stress
            .as_ref()
            .is_some_and(|c| c.run_id == self.run_id && c.frame == self.cursor);
        let Some(frame) = run.frames.get(self.cursor).filter(|_| !fresh) else {
            return;
        };
        let von_mises_pa = overshoot_core::fsi::stress::element_stresses(
            &run.mesh.mesh,
            &run.params,
            &frame.to_field(),
        )
        .map(|s| s.iter().map(|e| e.von_mises_pa as f32).collect())
        .map_err(|e| e.to_string());
        self.stress = Some(StressCache {
            run_id: self.run_id,
            frame: self.cursor,
            von_mises_pa,
        });
    }

    /// The von Mises stress of the cursor frame, if prepared.
    fn von_mises(&self) -> Option<Result<&[f32], &str>> {
        self.stress
            .as_ref()
            .filter(|c| c.run_id == self.run_id && c.frame == self.cursor)
            .map(|c| c.von_mises_pa.as_deref().map_err(String::as_str))
    }

    /// What the mesh view draws: the cursor frame of the run, or why not
    /// (`stale`: the run is of an earlier scene or mesh, see [`Self::is_stale`]).
    pub fn field_state(&self, stale: bool) -> Result<FieldState<'_>, &'static str> {
        let Some(run) = self.run.as_deref() else {
            return Err(if self.is_running() {
                "the simulation is still running"
            } else {
                "no simulation result yet (Simulation > Run, Ctrl+R)"
            });
        };
        if stale {
            return Err("the simulation result is of an earlier scene or mesh (Run again)");
        }
        let frame = run
            .frames
            .get(self.cursor)
            .ok_or("the run stored no frames")?;
        Ok(FieldState {
            frame,
            key: (self.run_id << 32) ^ self.cursor as u64,
            solid_vertex: &run.solid_vertex,
            solid_region: &run.solid_region,
            ranges: run.ranges,
            von_mises_pa: self.von_mises(),
        })
    }

    // --- per frame ------------------------------------------------------

    /// Take in a finished job; returns the status message to show.
    pub fn poll(&mut self) -> Option<Message> {
        let message = match self.worker.poll()? {
            SimEvent::Finished(run) => {
                let frames = run.frames.len();
                let message = match &run.end {
                    RunEnd::Complete => Message::info(format!(
                        "simulated {:.4} s: {frames} frames stored",
                        run.planned_end_s()
                    )),
                    RunEnd::Cancelled { t_s } => Message::info(format!(
                        "simulation cancelled at t = {t_s:.4} s; {frames} frames kept"
                    )),
                    RunEnd::Failed { message } => {
                        Message::error(format!("simulation stopped: {message}"))
                    }
                };
                self.run = Some(Arc::from(run));
                self.run_id += 1;
                self.cursor = self
                    .run
                    .as_ref()
                    .map_or(0, |r| r.frames.len().saturating_sub(1));
                self.playing = false;
                self.stress = None;
                message
            }
            SimEvent::CancelledEarly => Message::info("simulation cancelled before the first step"),
            SimEvent::Failed(message) => Message::error(format!("simulation failed: {message}")),
        };
        Some(message)
    }

    /// Move the play head while playing (call once per frame).
    pub fn advance(&mut self, ctx: &egui::Context) {
        if !self.playing {
            return;
        }
        let Some(run) = &self.run else {
            self.playing = false;
            return;
        };
        let dt_s = ctx.input(|i| i.stable_dt).min(0.1) as f64;
        self.play_head_s += dt_s * self.panel.speed;
        let last = run.frames.len().saturating_sub(1);
        while self.cursor < last && run.frames[self.cursor + 1].t_s <= self.play_head_s {
            self.cursor += 1;
        }
        if self.cursor >= last {
            self.playing = false;
        }
        ctx.request_repaint();
    }

    /// Keys: Ctrl+R runs, Escape cancels a run; with no text field focused,
    /// ←/→ step a frame, Home/End jump to the ends, Space plays/pauses.
    pub fn shortcuts(&self, ui: &mut egui::Ui, commands: &mut Vec<Command>) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let run = KeyboardShortcut::new(Modifiers::COMMAND, Key::R);
        if ui.input_mut(|i| i.consume_shortcut(&run)) {
            commands.push(Command::Simulation(SimCommand::Run));
        }
        if self.is_running() && ui.input(|i| i.key_pressed(Key::Escape)) {
            commands.push(Command::Simulation(SimCommand::Cancel));
        }
        if self.run.is_none() || ui.ctx().memory(|m| m.focused().is_some()) {
            return;
        }
        let keys = [
            (Key::ArrowRight, SimCommand::Step(1)),
            (Key::ArrowLeft, SimCommand::Step(-1)),
            (Key::Home, SimCommand::Seek(0)),
            (Key::End, SimCommand::Seek(usize::MAX)),
            (Key::Space, SimCommand::SetPlaying(!self.playing)),
        ];
        for (key, command) in keys {
            if ui.input_mut(|i| i.consume_key(Modifiers::NONE, key)) {
                commands.push(Command::Simulation(command));
            }
        }
    }

    /// Apply one command; returns a status message when there is one to show.
    /// `inputs` is what [`SimCommand::Run`] starts from (unused otherwise).
    pub fn apply(
        &mut self,
        command: SimCommand,
        inputs: RunInputs,
        ctx: &egui::Context,
    ) -> Option<Message> {
        let frame_count = self.run.as_ref().map_or(0, |r| r.frames.len());
        let last = frame_count.saturating_sub(1);
        match command {
            SimCommand::Run => return self.start(inputs, ctx),
            SimCommand::Cancel => self.worker.cancel(),
            SimCommand::Seek(index) => self.seek(index.min(last)),
            SimCommand::Step(delta) => {
                let index = (self.cursor as i64 + delta).clamp(0, last as i64) as usize;
                self.seek(index);
            }
            SimCommand::SeekTime(t_s) => {
                if let Some(run) = &self.run {
                    let index = run
                        .frames
                        .iter()
                        .enumerate()
                        .min_by(|a, b| (a.1.t_s - t_s).abs().total_cmp(&(b.1.t_s - t_s).abs()))
                        .map_or(0, |(i, _)| i);
                    self.seek(index);
                }
            }
            SimCommand::SetPlaying(on) => {
                if on && frame_count > 1 {
                    if self.cursor >= last {
                        self.cursor = 0; // play again from the start
                    }
                    self.play_head_s = self.run.as_ref().map_or(0.0, |r| r.frames[self.cursor].t_s);
                    self.playing = true;
                } else {
                    self.playing = false;
                }
            }
        }
        None
    }

    fn seek(&mut self, index: usize) {
        self.cursor = index;
        self.playing = false;
    }

    fn start(&mut self, now: RunInputs, ctx: &egui::Context) -> Option<Message> {
        let end_override_s = match self.panel.end_override_s() {
            Ok(end) => end,
            Err(message) => return Some(Message::error(message)),
        };
        let Some(mesh) = now.mesh.filter(|_| now.mesh_is_current) else {
            return Some(Message::error(
                "cannot run: the mesh is not of the current scene yet (wait for the remesh, or Mesh > Remesh now)",
            ));
        };
        self.playing = false;
        let ctx = ctx.clone();
        self.worker.start(
            RunRequest {
                scene: now.scene,
                scene_dir: now.scene_dir,
                mesh,
                mesh_generation: now.mesh_generation,
                end_override_s,
                budget_bytes: self.budget_bytes,
                reduced_states: self
                    .panel
                    .reduced_preview
                    .then_some(timeline::REDUCED_PREVIEW_STATES),
            },
            move || ctx.request_repaint(),
        );
        Some(Message::info("simulation started"))
    }

    /// Draw the timeline panel (run controls, scrubber, plots). `stale`: see
    /// [`Self::is_stale`]; `can_run`: a mesh of the current scene is shown.
    pub fn timeline_ui(
        &mut self,
        ui: &mut egui::Ui,
        stale: bool,
        can_run: bool,
        commands: &mut Vec<Command>,
    ) {
        let view = timeline::TimelineView {
            run: self.run.as_deref(),
            cursor: self.cursor,
            playing: self.playing,
            progress: self.worker.progress(),
            cancelling: self.worker.is_cancelling(),
            stale,
            can_run,
        };
        self.panel.ui(ui, view, commands);
    }
}
