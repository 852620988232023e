//! The app's side of crash recovery (`crate::recovery`): the key and the
//! snapshot of its workspace, the check at start, the restore offer, Restore
//! and Discard, the clean exit, and the test-only hooks.
//!
//! Saved: the scene (full TOML, dirty flag, path), the open recording (path,
//! metadata overrides, whether it was analysed), fit and diagnosis results
//! (their Export JSON, the fitted scene). Worth a file only when something
//! would be lost: unsaved edits, a result, or a recording other than the
//! one opened at start; otherwise the file is removed.
//!
//! Restore puts the scene back as one undoable step (Undo returns to the
//! scene of this start), with its dirty flag and path, re-opens the
//! recording if its file is still there (and says so when it is gone), and
//! writes a fit's or diagnosis's JSON beside the recovery file
//! (`recovered-fit.json`, `recovered-fitted-scene.toml`,
//! `recovered-diagnosis.json`): the panels cannot take a result back in,
//! the fit can be re-run from the restored scene and recording.

use super::OvershootApp;
use crate::command::Command;
use crate::panels::Message;
use crate::recovery::file::{self, RecordingState, Recovered, ResultState, SceneState, Snapshot};
use crate::recovery::{Autosave, TestHooks, offer};
use overshoot_core::imaging::MetadataOverrides;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What changes when the saved workspace does: compared every frame, so
/// counters and paths only, no copies of the data.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct WorkspaceKey {
    scene_edits: u64,
    dirty: bool,
    scene_path: Option<PathBuf>,
    recording: Option<PathBuf>,
    overrides: Option<MetadataOverrides>,
    analysed: bool,
    fit_generation: u64,
    diagnosis_generation: u64,
}

/// The app's recovery state.
#[derive(Default)]
pub(super) struct Recovery {
    /// Off in the in-process tests that give no folder, and when the
    /// folder's file could not be moved aside.
    autosave: Option<Autosave<WorkspaceKey>>,
    /// A recovery file found at start, waiting for the user's answer.
    offer: Option<Recovered>,
    /// Why the file found at start was not used, until acknowledged.
    notice: Option<String>,
    /// The recording open at start (the bundled one): not worth a file alone.
    startup_recording: Option<PathBuf>,
    hooks: TestHooks,
    /// Counts every replacement of the scene (edits, open, undo, restore).
    pub(super) scene_edits: u64,
    /// Restore has run (the restore hook then writes what it restored).
    restored: bool,
}

impl Recovery {
    /// Recovery in `dir` (`None`: off). Looks for a file left by a crash;
    /// returns the message for the status bar when there was a problem.
    pub(super) fn start(
        dir: Option<PathBuf>,
        hooks: TestHooks,
        startup_recording: Option<PathBuf>,
    ) -> (Self, Option<Message>) {
        let mut recovery = Self {
            hooks,
            startup_recording,
            ..Self::default()
        };
        let Some(dir) = dir else {
            return (recovery, None);
        };
        let path = dir.join(file::FILE_NAME);
        let mut message = None;
        if path.exists() {
            match file::read(&path) {
                Ok(r) if file::writer_is_running(&r.snapshot) => {
                    let text = format!(
                        "another Overshoot (pid {}) is running and autosaving into {}: this window does not autosave",
                        r.snapshot.pid,
                        path.display()
                    );
                    return (recovery, Some(Message::error(text)));
                }
                Ok(r) => recovery.offer = Some(r),
                Err(e) => match file::move_aside(&path) {
                    Ok(bad) => {
                        let text =
                            format!("{e}; it was moved to {} and is not restored", bad.display());
                        recovery.notice = Some(text.clone());
                        message = Some(Message::error(text));
                    }
                    Err(move_error) => {
                        let text = format!(
                            "{e}; it cannot be moved aside ({move_error}), so autosave is off to keep it"
                        );
                        recovery.notice = Some(text.clone());
                        return (recovery, Some(Message::error(text)));
                    }
                },
            }
        }
        let mut autosave = Autosave::new(path);
        // Nothing is written over a file the user has not answered for.
        autosave.set_paused(recovery.offer.is_some());
        recovery.autosave = Some(autosave);
        (recovery, message)
    }
}

impl OvershootApp {
    // --- read access, for tests --------------------------------------------

    /// The recovery file found at start, while the offer waits for an answer.
    pub fn recovery_offer(&self) -> Option<&Recovered> {
        self.recovery.offer.as_ref()
    }

    /// Why the recovery file found at start was not used (until OK).
    pub fn recovery_notice(&self) -> Option<&str> {
        self.recovery.notice.as_deref()
    }

    /// The recovery file, when autosave is on.
    pub fn recovery_path(&self) -> Option<&Path> {
        self.recovery.autosave.as_ref().map(Autosave::path)
    }

    /// How many recovery files the writer has written.
    pub fn recovery_writes(&self) -> u64 {
        self.recovery
            .autosave
            .as_ref()
            .map_or(0, |a| a.report().writes)
    }

    /// What the last autosave cost: the snapshot on the UI thread and the
    /// encode + atomic write on the writer thread (ms).
    pub fn recovery_timings_ms(&self) -> (Option<f64>, Option<f64>) {
        self.recovery.autosave.as_ref().map_or((None, None), |a| {
            (a.last_snapshot_ms(), a.report().last_write_ms)
        })
    }

    /// Answer the restore offer (`Command::AnswerRecovery`, what its buttons send).
    pub(super) fn answer_recovery_offer(&mut self, answer: offer::Answer, ctx: &egui::Context) {
        let Some(r) = self.recovery.offer.take() else {
            return;
        };
        if let Some(a) = &mut self.recovery.autosave {
            if answer == offer::Answer::Discard {
                a.remove();
            }
            a.set_paused(false);
        }
        match answer {
            offer::Answer::Restore => self.restore(r, ctx),
            offer::Answer::Discard => {
                self.status.message = Some(Message::info(format!(
                    "discarded the recovery file {}",
                    r.path.display()
                )));
            }
        }
    }

    pub(super) fn dismiss_recovery_notice(&mut self) {
        self.recovery.notice = None;
    }

    // --- per frame ------------------------------------------------------------

    /// The offer, on top of everything (called after the panels).
    pub(super) fn recovery_ui(&mut self, ctx: &egui::Context) {
        // Mid-session: once the first mesh is on screen.
        if self.recovery.hooks.edit.is_some() && self.mesh_generation > 0 {
            self.apply_test_edit();
        }
        if let Some(text) = &self.recovery.notice
            && offer::notice_ui(ctx, text)
        {
            self.commands.push(Command::DismissRecoveryNotice);
        }
        let Some(r) = &self.recovery.offer else {
            if self.recovery.restored
                && let Some(out) = self.recovery.hooks.restore_to.take()
            {
                self.write_restored_state(&out);
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            return;
        };
        let answer = if self.recovery.hooks.restore_to.is_some() {
            Some(offer::Answer::Restore)
        } else {
            offer::ui(ctx, r)
        };
        if let Some(answer) = answer {
            self.commands.push(Command::AnswerRecovery(answer));
        }
    }

    /// Autosave when the workspace changed (called at the end of the frame).
    pub(super) fn autosave_tick(&mut self, ctx: &egui::Context) {
        let Some(mut autosave) = self.recovery.autosave.take() else {
            return;
        };
        if let Some(e) = autosave.take_error() {
            self.status.message = Some(Message::error(format!("autosave: {e}")));
        }
        let key = self.workspace_key();
        if let Some(due) = autosave.tick(Instant::now(), &key, || self.snapshot()) {
            ctx.request_repaint_after(due);
        }
        self.recovery.autosave = Some(autosave);
    }

    /// A clean exit removes the recovery file (kept while the offer waits).
    pub(super) fn recovery_on_exit(&mut self) {
        if self.recovery.offer.is_none()
            && let Some(a) = &mut self.recovery.autosave
        {
            a.finish_clean();
        }
    }

    // --- what is saved ---------------------------------------------------------

    fn workspace_key(&self) -> WorkspaceKey {
        WorkspaceKey {
            scene_edits: self.recovery.scene_edits,
            dirty: self.dirty,
            scene_path: self.scene_path.clone(),
            recording: self.experiment_view.recording_path().map(Path::to_path_buf),
            overrides: self.experiment_view.overrides().cloned(),
            analysed: self.experiment_view.analysis().is_some(),
            fit_generation: self.lab.fit.result_generation(),
            diagnosis_generation: self.lab.diagnose.result_generation(),
        }
    }

    /// The snapshot, or `None` when nothing would be lost.
    fn snapshot(&self) -> Option<Snapshot> {
        let recording = self
            .experiment_view
            .recording_path()
            .map(|path| RecordingState {
                path: path.to_path_buf(),
                overrides: self
                    .experiment_view
                    .overrides()
                    .cloned()
                    .unwrap_or_default(),
                analysed: self.experiment_view.analysis().is_some(),
            });
        let fit = self.lab.fit.fitted_scene().and_then(|scene| {
            Some(ResultState {
                summary: self.lab.fit.summary()?,
                json: self.lab.fit.result_json().ok()?,
                scene_toml: Some(scene.to_toml()),
            })
        });
        let diagnosis = self.lab.diagnose.result().and_then(|_| {
            Some(ResultState {
                summary: self.lab.diagnose.summary()?,
                json: self.lab.diagnose.result_json().ok()?,
                scene_toml: None,
            })
        });
        let other_recording = recording.as_ref().is_some_and(|r| {
            Some(&r.path) != self.recovery.startup_recording.as_ref()
                || r.overrides != MetadataOverrides::default()
        });
        if !self.dirty && fit.is_none() && diagnosis.is_none() && !other_recording {
            return None;
        }
        let mut snapshot = Snapshot::new(SceneState {
            dirty: self.dirty,
            path: self.scene_path.clone(),
            toml: self.scene.to_toml(),
        });
        snapshot.recording = recording;
        snapshot.fit = fit;
        snapshot.diagnosis = diagnosis;
        Some(snapshot)
    }

    // --- restore -----------------------------------------------------------------

    fn restore(&mut self, r: Recovered, ctx: &egui::Context) {
        self.recovery.restored = true;
        let s = r.snapshot;
        let when = offer::format_utc(s.saved_unix_ms);
        let previous = std::mem::replace(&mut self.scene, r.scene);
        self.undo.push((
            previous,
            self.dirty,
            format!("restore of the work from {when}"),
        ));
        let file_gone = s.scene.path.as_deref().is_some_and(|p| !p.exists());
        self.dirty = s.scene.dirty || file_gone;
        self.scene_path = s.scene.path.clone();
        self.recovery.scene_edits += 1;
        self.editor.reset();
        self.mesh_view.fit();
        self.remesh_requested = true;

        let mut notes = vec![format!("restored the work from {when}")];
        let mut problem = false;
        if file_gone && let Some(p) = &s.scene.path {
            notes.push(format!(
                "its scene file {} is gone (Save to write it)",
                p.display()
            ));
        }
        if let Some(rec) = &s.recording {
            if rec.path.exists() {
                self.experiment_view.open(&rec.path);
                let reopened = match self.experiment_view.open_error() {
                    Some(e) => Err(e.to_string()),
                    None if rec.overrides != MetadataOverrides::default() => {
                        self.experiment_view.restore_overrides(&rec.overrides)
                    }
                    None => Ok(()),
                };
                match reopened {
                    Ok(()) => notes.push(format!("re-opened the recording {}", rec.path.display())),
                    Err(e) => {
                        problem = true;
                        notes.push(format!("the recording {}: {e}", rec.path.display()));
                    }
                }
            } else {
                problem = true;
                notes.push(format!(
                    "the recording {} is gone and was not re-opened",
                    rec.path.display()
                ));
            }
        }
        match self.keep_results(&r.path, &s) {
            Ok(Some(kept)) => notes.push(kept),
            Ok(None) => {}
            Err(e) => {
                problem = true;
                notes.push(e);
            }
        }
        let text = notes.join("; ");
        self.status.message = Some(if problem {
            Message::error(text)
        } else {
            Message::info(text)
        });
        ctx.request_repaint();
    }

    /// Write the results the panels cannot take back beside the recovery file.
    fn keep_results(&self, recovery_path: &Path, s: &Snapshot) -> Result<Option<String>, String> {
        let dir = recovery_path.parent().unwrap_or(Path::new("."));
        let mut files = Vec::new();
        if let Some(fit) = &s.fit {
            files.push((
                dir.join("recovered-fit.json"),
                fit.json.clone().into_bytes(),
            ));
            if let Some(scene) = &fit.scene_toml {
                files.push((
                    dir.join("recovered-fitted-scene.toml"),
                    scene.clone().into_bytes(),
                ));
            }
        }
        if let Some(d) = &s.diagnosis {
            files.push((
                dir.join("recovered-diagnosis.json"),
                d.json.clone().into_bytes(),
            ));
        }
        if files.is_empty() {
            return Ok(None);
        }
        overshoot_core::atomic_io::write_all_atomic(&files)
            .map_err(|e| format!("the fit/diagnosis results could not be kept: {e}"))?;
        let names: Vec<String> = files.iter().map(|(p, _)| p.display().to_string()).collect();
        Ok(Some(format!(
            "fit/diagnosis results kept in {} (run Fit / Diagnose again to see them here)",
            names.join(", ")
        )))
    }

    // --- test-only hooks (`crate::recovery::test_hooks`) ---------------------------

    fn apply_test_edit(&mut self) {
        let Some((key, value)) = self.recovery.hooks.edit.take() else {
            return;
        };
        let edited = crate::scene_fields::find_field(&key)
            .ok_or_else(|| format!("no scene editor field `{key}`"))
            .and_then(|field| crate::scene_fields::apply_edit(&self.scene, &field, &value));
        match edited {
            Ok(scene) => {
                eprintln!(
                    "overshoot: test edit {key} = {value} at unix_ms={}",
                    file::now_unix_ms()
                );
                self.commands.push(Command::SetScene {
                    scene: Box::new(scene),
                    change: format!("{key} = {value} (test edit)"),
                });
            }
            Err(e) => {
                eprintln!("overshoot: test edit {key} = {value} refused: {e}");
                self.status.message = Some(Message::error(format!("test edit: {e}")));
            }
        }
    }

    fn write_restored_state(&self, out: &Path) {
        let state = serde_json::json!({
            "scene_toml": self.scene.to_toml(),
            "dirty": self.dirty,
            "scene_path": self.scene_path,
            "undo_depth": self.undo.len(),
            "recording": self.experiment_view.recording_path(),
            "message": self.status.message.as_ref().map(|m| m.text.clone()),
        });
        let text = serde_json::to_string_pretty(&state).unwrap_or_default();
        if let Err(e) = overshoot_core::atomic_io::write_atomic(out, text.as_bytes()) {
            eprintln!("overshoot: test restore: {e}");
        }
    }
}
