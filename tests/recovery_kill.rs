//! The real kill test of the autosave (issue 18, "Nothing lost"): the real
//! `overshoot` binary in a window on a virtual X display (Xvfb; wgpu on
//! Mesa's software renderer), one scene edit through the editor's path
//! once the first mesh is shown (the test-only hook
//! `OVERSHOOT_TEST_EDIT`), the recovery file awaited,
//! then `SIGKILL`. The file must parse and hold the edit; a second start on
//! the same recovery folder (hook `OVERSHOOT_TEST_RESTORE_TO`: answer
//! Restore, write what was restored, close the window) must put the edit
//! back, and its clean exit must remove the file.
//!
//! Needs `Xvfb` (installed by `scripts/install-system-deps.sh`), started on
//! a free display (`-displayfd`); `OVERSHOOT_TEST_DISPLAY=:N` uses display
//! `:N` instead. Run with `--nocapture` for the
//! figures (time from the edit to the first write, total time).

use overshoot::recovery::file;
use overshoot::recovery::test_hooks::{EDIT_ENV, RESTORE_TO_ENV};
use overshoot_core::scene::Scene;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long either start may take to do its part.
const TIMEOUT: Duration = Duration::from_secs(40);

/// The lens thickness the edit types (the editor's unit: mm).
const EDIT: &str = "geometry.lens_thickness=7.05";

/// Kills and reaps the processes it holds, and removes the folder, on drop
/// (also when an assertion fails).
struct Cleanup {
    children: Vec<Child>,
    dir: PathBuf,
}

impl Drop for Cleanup {
    fn drop(&mut self) {
        for child in &mut self.children {
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A virtual display: `Xvfb -displayfd 1` prints the number it took.
fn start_xvfb(cleanup: &mut Cleanup) -> String {
    if let Ok(display) = std::env::var("OVERSHOOT_TEST_DISPLAY") {
        return display;
    }
    let mut xvfb = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1600x1000x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb is needed for the kill test (scripts/install-system-deps.sh installs it)");
    let stdout = xvfb.stdout.take().expect("piped stdout");
    cleanup.children.push(xvfb);
    let mut line = String::new();
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("Xvfb's display number");
    let number = line.trim();
    assert!(!number.is_empty(), "Xvfb did not start (no display number)");
    format!(":{number}")
}

/// The app on `display` with the recovery folder and hooks of this test.
fn start_app(dir: &Path, display: &str, hook: (&str, &str), log: &Path) -> Child {
    let runtime = dir.join("runtime");
    std::fs::create_dir_all(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    Command::new(env!("CARGO_BIN_EXE_overshoot"))
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &runtime)
        // eframe's storage (recent files) stays inside the test folder.
        .env("XDG_DATA_HOME", dir.join("data"))
        .env("XDG_CONFIG_HOME", dir.join("config"))
        .env(file::DIR_ENV, dir.join("recovery"))
        .env_remove(EDIT_ENV)
        .env_remove(RESTORE_TO_ENV)
        .env(hook.0, hook.1)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .expect("the overshoot binary starts")
}

/// Wait until `done()` or panic with `what` and the app's log.
fn wait_until(what: &str, child: &mut Child, log: &Path, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        if let Ok(Some(status)) = child.try_wait() {
            panic!(
                "{what}: the app exited ({status}) first; its log:\n{}",
                std::fs::read_to_string(log).unwrap_or_default()
            );
        }
        assert!(
            start.elapsed() < TIMEOUT,
            "{what}: not after {TIMEOUT:?}; the app's log:\n{}",
            std::fs::read_to_string(log).unwrap_or_default()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The instant (Unix ms) the app's log says the test edit was made.
fn edit_unix_ms(log: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(log).ok()?;
    let at = text.split("unix_ms=").nth(1)?;
    at.split_whitespace().next()?.parse().ok()
}

fn lens_thickness_mm(scene: &Scene) -> f64 {
    scene.geometry.lens_thickness.si() * 1e3
}

#[test]
fn a_killed_app_leaves_its_edit_in_the_recovery_file_and_the_next_start_restores_it() {
    let started = Instant::now();
    let dir = std::env::temp_dir().join(format!("overshoot-kill-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut cleanup = Cleanup {
        children: Vec::new(),
        dir: dir.clone(),
    };
    let display = start_xvfb(&mut cleanup);
    let recovery = dir.join("recovery").join(file::FILE_NAME);

    // 1. Start, edit, wait for the recovery file, kill -9.
    let log1 = dir.join("first.log");
    let mut app = start_app(&dir, &display, (EDIT_ENV, EDIT), &log1);
    let spawned = Instant::now();
    wait_until("the recovery file", &mut app, &log1, || recovery.exists());
    let to_file_s = spawned.elapsed().as_secs_f64();
    app.kill().expect("SIGKILL");
    let status = app.wait().unwrap();
    assert!(!status.success(), "killed: {status}");

    let left = file::read(&recovery).unwrap_or_else(|e| panic!("{e}"));
    assert!(left.snapshot.scene.dirty);
    assert!(
        (lens_thickness_mm(&left.scene) - 7.05).abs() < 1e-9,
        "the edit is in the file: {} mm",
        lens_thickness_mm(&left.scene)
    );
    let recording = left
        .snapshot
        .recording
        .as_ref()
        .expect("the open recording is saved");
    assert_eq!(
        recording.path,
        overshoot::experiment_view::bundled_recording_dir()
    );
    let edit_ms = edit_unix_ms(&log1).expect("the app logs the test edit");
    let write_delay_ms = left.snapshot.saved_unix_ms.saturating_sub(edit_ms);

    // 2. Start again on the same folder: the offer, answered Restore.
    let restored_json = dir.join("restored.json");
    let log2 = dir.join("second.log");
    let mut app = start_app(
        &dir,
        &display,
        (RESTORE_TO_ENV, restored_json.to_str().unwrap()),
        &log2,
    );
    let respawned = Instant::now();
    wait_until("the restored state", &mut app, &log2, || {
        restored_json.exists()
    });
    // The hook closes the window: a clean exit.
    let exit_start = Instant::now();
    let status = loop {
        if let Some(status) = app.try_wait().unwrap() {
            break status;
        }
        assert!(
            exit_start.elapsed() < TIMEOUT,
            "the app did not exit after closing its window; log:\n{}",
            std::fs::read_to_string(&log2).unwrap_or_default()
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let restart_s = respawned.elapsed().as_secs_f64();
    assert!(status.success(), "clean exit: {status}");

    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&restored_json).unwrap()).unwrap();
    let scene = Scene::from_toml_str(state["scene_toml"].as_str().unwrap(), &restored_json)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (lens_thickness_mm(&scene) - 7.05).abs() < 1e-9,
        "restored: {} mm",
        lens_thickness_mm(&scene)
    );
    assert_eq!(state["dirty"], true, "{state}");
    assert_eq!(
        state["undo_depth"], 1,
        "Restore is one undoable step: {state}"
    );
    assert_eq!(
        state["recording"].as_str().map(PathBuf::from),
        Some(overshoot::experiment_view::bundled_recording_dir()),
        "the recording is re-opened: {state}"
    );
    assert!(!recovery.exists(), "a clean exit removes the recovery file");
    eprintln!(
        "kill test: recovery file {write_delay_ms} ms after the edit ({to_file_s:.2} s after the spawn); \
         restart, restore and clean exit {restart_s:.2} s; total {:.2} s",
        started.elapsed().as_secs_f64()
    );
}
