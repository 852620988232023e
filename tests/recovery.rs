//! GUI tests of the autosave in the real app (egui_kittest, wgpu): an edit
//! reaches the recovery file within the debounce; a start that finds the
//! file offers to restore it and Restore puts the edit back, undoably;
//! Discard removes it; a save with nothing else to keep removes it; a
//! corrupt file is reported and moved aside. The real-binary kill test is
//! `recovery_kill.rs`.

mod common;

use common::{app_harness, step_until, type_into_field, wait_for_mesh};
use egui_kittest::kittest::Queryable;
use overshoot::AppOptions;
use overshoot::command::Command;
use overshoot::recovery::autosave::MIN_INTERVAL;
use overshoot::recovery::file;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A fresh folder for one test, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "overshoot-recovery-gui-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn file(&self) -> PathBuf {
        self.0.join(file::FILE_NAME)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn options(dir: &Path) -> AppOptions {
    AppOptions {
        recovery_dir: Some(dir.to_path_buf()),
        ..AppOptions::model_workspace()
    }
}

fn lens_mm(app: &overshoot::OvershootApp) -> f64 {
    app.scene().geometry.lens_thickness.si() * 1e3
}

#[test]
fn an_edit_is_autosaved_and_the_next_start_offers_to_restore_it() {
    let dir = TempDir::new("restore");
    let mut harness = app_harness(options(&dir.0));
    wait_for_mesh(&mut harness, 0);
    assert!(!dir.file().exists(), "nothing written before a change");
    assert!(harness.state().recovery_offer().is_none());

    let edited = Instant::now();
    type_into_field(&mut harness, "Lens thickness", "7.1");
    step_until(&mut harness, "the recovery file", |a| {
        a.recovery_writes() >= 1
    });
    let delay = edited.elapsed();
    assert!(
        delay < MIN_INTERVAL + Duration::from_secs(1),
        "written {delay:?} after the edit"
    );
    let (snapshot_ms, write_ms) = harness.state().recovery_timings_ms();
    let snapshot_ms = snapshot_ms.expect("a snapshot was taken");
    eprintln!(
        "autosave: written {delay:?} after the edit; snapshot {snapshot_ms:.3} ms on the UI thread, encode + write {:.2} ms on the writer",
        write_ms.unwrap_or(f64::NAN)
    );
    assert!(snapshot_ms < 20.0, "the UI thread's part: {snapshot_ms} ms");
    let left = file::read(&dir.file()).unwrap_or_else(|e| panic!("{e}"));
    assert!(left.snapshot.scene.dirty);
    assert!((left.scene.geometry.lens_thickness.si() - 7.1e-3).abs() < 1e-12);
    // No clean exit (as after a crash): the file stays.
    drop(harness);
    assert!(dir.file().exists());

    let mut harness = app_harness(options(&dir.0));
    harness.run_steps(4);
    assert!(harness.state().recovery_offer().is_some());
    harness.get_by_label_contains("Restore unsaved work from");
    harness.get_by_label_contains("with unsaved edits");
    assert!(
        (lens_mm(harness.state()) - 7.4).abs() < 1e-9,
        "not before the answer"
    );
    harness.get_by_label("Restore").click_accesskit();
    harness.run_steps(3);
    let app = harness.state();
    assert!(app.recovery_offer().is_none());
    assert!(
        (lens_mm(app) - 7.1).abs() < 1e-9,
        "restored: {} mm",
        lens_mm(app)
    );
    assert!(app.is_dirty());
    assert_eq!(app.undo_depth(), 1, "Restore is one undoable step");
    let message = app.message().map(|m| m.text.clone()).unwrap_or_default();
    assert!(message.contains("restored the work from"), "{message}");
    // The restored work is saved again, then Undo goes back to this start's scene.
    step_until(&mut harness, "the restored state's file", |a| {
        a.recovery_writes() >= 1
    });
    harness.state_mut().submit(Command::UndoScene);
    harness.run_steps(2);
    assert!((lens_mm(harness.state()) - 7.4).abs() < 1e-9);
}

#[test]
fn discard_removes_the_recovery_file() {
    let dir = TempDir::new("discard");
    let mut harness = app_harness(options(&dir.0));
    wait_for_mesh(&mut harness, 0);
    type_into_field(&mut harness, "Lens thickness", "7.2");
    step_until(&mut harness, "the recovery file", |a| {
        a.recovery_writes() >= 1
    });
    drop(harness);

    let mut harness = app_harness(options(&dir.0));
    harness.run_steps(4);
    harness.get_by_label("Discard").click_accesskit();
    harness.run_steps(3);
    assert!(harness.state().recovery_offer().is_none());
    assert!((lens_mm(harness.state()) - 7.4).abs() < 1e-9);
    let deadline = Instant::now() + Duration::from_secs(10);
    while dir.file().exists() {
        assert!(Instant::now() < deadline, "the file is still there");
        harness.step();
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn saving_with_nothing_else_to_keep_removes_the_recovery_file() {
    let dir = TempDir::new("save");
    let mut harness = app_harness(options(&dir.0));
    wait_for_mesh(&mut harness, 0);
    type_into_field(&mut harness, "Lens thickness", "7.2");
    step_until(&mut harness, "the recovery file", |a| {
        a.recovery_writes() >= 1
    });
    assert!(dir.file().exists());
    let scene_file = dir.0.join("saved.toml");
    harness
        .state_mut()
        .submit(Command::SaveSceneTo(scene_file.clone()));
    harness.run_steps(2);
    assert!(!harness.state().is_dirty());
    // The next write (after the interval) is the removal.
    step_until(&mut harness, "the removal", |_| !dir.file().exists());
    assert!(scene_file.exists());
}

#[test]
fn a_corrupt_recovery_file_is_reported_and_moved_aside() {
    let dir = TempDir::new("corrupt");
    std::fs::write(
        dir.file(),
        "format = \"overshoot-recovery\"\nversion = 1\n[scene\n",
    )
    .unwrap();
    let mut harness = app_harness(options(&dir.0));
    harness.run_steps(3);
    let app = harness.state();
    assert!(app.recovery_offer().is_none(), "nothing to offer");
    let message = app.message().expect("a message").text.clone();
    assert!(message.contains(file::FILE_NAME), "{message}");
    assert!(message.contains("recovery.toml.bad"), "{message}");
    assert!(!dir.file().exists());
    assert!(
        dir.0.join("recovery.toml.bad").exists(),
        "kept, not deleted"
    );
    // It stays on screen (the status line is soon replaced) until OK.
    let notice = app.recovery_notice().expect("a notice").to_string();
    assert_eq!(notice, message);
    harness.get_by_label("The recovery file could not be used");
    harness.get_by_label("OK").click_accesskit();
    harness.run_steps(2);
    assert!(harness.state().recovery_notice().is_none());

    // A file of a newer version: refused as such, also moved aside.
    let dir = TempDir::new("newer");
    std::fs::write(dir.file(), "format = \"overshoot-recovery\"\nversion = 7\n").unwrap();
    let mut harness = app_harness(options(&dir.0));
    harness.run_steps(3);
    let message = harness.state().message().expect("a message").text.clone();
    assert!(message.contains("version 7"), "{message}");
    assert!(dir.0.join("recovery.toml.bad").exists());
}

/// A recovery file as a crashed app would leave it, holding `recording`.
fn leave_recovery_file(dir: &TempDir, recording: file::RecordingState) {
    let scene = overshoot_core::scene::keys::set_si(
        &overshoot_core::scene::Scene::porcine_default(),
        "geometry.lens_thickness",
        7.3e-3,
    )
    .unwrap();
    let mut snapshot = file::Snapshot::new(file::SceneState {
        dirty: true,
        path: None,
        toml: scene.to_toml(),
    });
    snapshot.pid = 0; // not a running process of this program
    snapshot.recording = Some(recording);
    file::write(&dir.file(), &snapshot).unwrap();
}

#[test]
fn restore_says_so_when_the_recording_is_gone() {
    let dir = TempDir::new("gone");
    let gone = dir.0.join("moved-away.cihx");
    leave_recovery_file(
        &dir,
        file::RecordingState {
            path: gone.clone(),
            analysed: true,
            overrides: Default::default(),
        },
    );
    let mut harness = app_harness(options(&dir.0));
    harness.run_steps(4);
    harness.get_by_label_contains("the file is gone");
    harness.get_by_label("Restore").click_accesskit();
    harness.run_steps(3);
    let app = harness.state();
    assert!(
        (lens_mm(app) - 7.3).abs() < 1e-9,
        "the scene is restored all the same"
    );
    let message = app.message().expect("a message");
    assert_eq!(message.level, overshoot::panels::MessageLevel::Error);
    assert!(
        message
            .text
            .contains(&format!("the recording {} is gone", gone.display())),
        "{}",
        message.text
    );
}

#[test]
fn restore_reopens_the_recording_with_its_metadata_overrides() {
    let dir = TempDir::new("reopen");
    let recording = overshoot::experiment_view::bundled_recording_dir();
    let overrides = overshoot_core::imaging::MetadataOverrides {
        fps: Some(1500.0),
        ..Default::default()
    };
    leave_recovery_file(
        &dir,
        file::RecordingState {
            path: recording.clone(),
            analysed: false,
            overrides: overrides.clone(),
        },
    );
    let mut harness = app_harness(options(&dir.0));
    harness.run_steps(4);
    harness.get_by_label("Restore").click_accesskit();
    harness.run_steps(3);
    let app = harness.state();
    let message = app.message().expect("a message").text.clone();
    assert!(message.contains("re-opened the recording"), "{message}");
    let view = app.experiment_view();
    assert_eq!(view.recording_path(), Some(recording.as_path()));
    assert_eq!(view.overrides(), Some(&overrides));
    assert_eq!(view.calibration().map(|c| c.fps), Some(1500.0));
}
