//! # overshoot (the desktop app)
//!
//! A thin eframe/egui shell over `overshoot-core`: it shows core values and
//! sends edits back, and never computes physics itself.
//!
//! How the pieces talk (the rerun habit): panels draw from a read-only view of
//! the app state and push [`command::Command`]s; [`app::OvershootApp`] applies
//! them in one place after the frame's UI has run. Long work (remeshing, the
//! simulation) runs on worker threads ([`worker`]) that reports progress and can be cancelled;
//! file dialogs run on their own threads ([`file_dialog`]) so the window never
//! freezes.
//!
//! Modules:
//! - [`app`]: the app state, the frame layout and the command handler.
//! - [`command`]: everything a panel can ask for.
//! - [`scene_fields`]: the table of editable scene fields and how a typed
//!   value is parsed and validated (validation itself is `Scene::validate`).
//! - [`panels`]: one struct per panel (menu bar, scene editor, status bar).
//! - [`mesh_view`]: the central mesh view, drawn by a wgpu paint callback.
//! - [`mesh_source`]: the one function that turns a scene into view data.
//! - [`worker`]: the one background job type (progress, cancel, latest
//!   wins); [`remesh`] runs the mesher on it.
//! - [`lab`]: the lab workspace — recorded and simulated frames, the mesh
//!   and one time axis; live parameters on the fast model; fit and
//!   diagnosis in the app.
//! - [`trace_plot`]: the one reusable plot of any number of traces.
//! - [`numbers`]: numbers that may be missing (NaN) written as "—".
//! - [`simulation`]: the FSI run off the UI thread (progress, cancel), its
//!   stored frames under a memory budget, and the timeline panel with the
//!   lens-pose plots.
//! - [`file_dialog`]: non-blocking open/save dialogs (rfd).
//! - [`recent`]: recent scene files, persisted through eframe storage.
//! - [`recovery`]: the autosave to a recovery file and the offer to
//!   restore it after a crash.
//! - [`optics_view`]: the right panel's Optics tab (ray diagram, rendered
//!   Purkinje image for a pose, off-thread, latest request wins).
//! - [`experiment_view`]: the right panel's Experiment tab (recording
//!   player with detection overlays, Analyze, the trace and its features).

pub mod app;
pub mod command;
pub mod experiment_view;
pub mod file_dialog;
pub mod lab;
pub mod mesh_source;
pub mod mesh_view;
pub mod numbers;
pub mod optics_view;
pub mod panels;
pub mod recent;
pub mod recovery;
pub mod remesh;
pub mod scene_fields;
pub mod simulation;
pub mod trace_plot;
pub mod worker;

pub use app::{AppOptions, OvershootApp};

#[cfg(test)]
mod glyph_tests;
