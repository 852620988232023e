//! The recovery file: what it holds, where it lives, how it is read and
//! written.
//!
//! One TOML file, `recovery.toml`, in the recovery folder
//! ([`default_dir`]): `$OVERSHOOT_RECOVERY_DIR` when set (tests), else
//! `$XDG_STATE_HOME/overshoot`, else `~/.local/state/overshoot`.
//!
//! ```toml
//! format = "overshoot-recovery"
//! version = 1
//! saved_unix_ms = 1798450000000
//! pid = 4242
//!
//! [scene]
//! dirty = true
//! path = "/home/me/eye.toml"          # absent: never saved
//! toml = '''                          # the whole scene as Scene::to_toml writes it
//! format = 1
//! ...'''
//!
//! [recording]                         # absent: none open
//! path = "/data/run7.cihx"
//! analysed = true                     # re-created by "Analyze" after a restore
//! [recording.overrides]               # the metadata editor's values
//! fps = 2000.0
//!
//! [fit]                               # absent: no fit result
//! summary = "zonules.youngs_modulus = 95.1 kPa ..."
//! json = "..."                        # fit.json as Export writes it
//! scene_toml = "..."                  # the fitted scene
//!
//! [diagnosis]                         # absent: no diagnosis
//! summary = "..."
//! json = "..."                        # diagnosis.json as Export writes it
//! ```
//!
//! Reading checks `format` and `version` first, so a file of a newer app is
//! refused as such ([`RecoveryError::Version`]) rather than as a list of
//! unknown keys, then the whole file (unknown keys refused), then the scene
//! it holds (`Scene::from_toml_str`: parsed and validated). Writing goes
//! through `overshoot_core::atomic_io::write_atomic` (a temporary beside
//! the file, `fsync`, rename): a reader sees the previous file or the new
//! one, never a part.

use overshoot_core::atomic_io::write_atomic;
use overshoot_core::imaging::MetadataOverrides;
use overshoot_core::scene::Scene;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The value of the `format` key.
pub const FORMAT: &str = "overshoot-recovery";
/// The version this app writes and reads.
pub const VERSION: i64 = 1;
/// The file's name inside the recovery folder.
pub const FILE_NAME: &str = "recovery.toml";
/// The environment variable that chooses the recovery folder.
pub const DIR_ENV: &str = "OVERSHOOT_RECOVERY_DIR";

const HEADER: &str = "# Overshoot recovery file: the unsaved work of a session that has not exited\n\
                      # cleanly. The app offers to restore it at its next start; do not edit.\n";

/// Everything the recovery file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`] when written by this app.
    pub version: i64,
    /// When the snapshot was taken (milliseconds since 1970-01-01 UTC).
    pub saved_unix_ms: u64,
    /// The process that wrote it.
    pub pid: u32,
    pub scene: SceneState,
    pub recording: Option<RecordingState>,
    pub fit: Option<ResultState>,
    pub diagnosis: Option<ResultState>,
}

/// The scene being edited.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneState {
    /// It differed from its file (or had never been saved).
    pub dirty: bool,
    /// The file it was opened from or saved to.
    pub path: Option<PathBuf>,
    /// The whole scene, as `Scene::to_toml` writes it.
    pub toml: String,
}

/// The open recording: cheap to re-create from its file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingState {
    pub path: PathBuf,
    /// An analysis was on screen (it is redone from the file, not stored).
    pub analysed: bool,
    /// The metadata editor's values (frame rate, pixel pitch, magnification).
    #[serde(default)]
    pub overrides: MetadataOverrides,
}

/// A fit or diagnosis result, kept as the JSON its Export writes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResultState {
    /// One line for the restore offer.
    pub summary: String,
    /// The result's JSON (`fit.json` / `diagnosis.json`).
    pub json: String,
    /// The fitted scene's TOML (fits only).
    pub scene_toml: Option<String>,
}

/// A recovery file that passed every check.
#[derive(Clone, Debug)]
pub struct Recovered {
    pub path: PathBuf,
    pub snapshot: Snapshot,
    /// The scene of `snapshot.scene.toml`, parsed and validated.
    pub scene: Scene,
}

/// Why a recovery file was not read or written.
#[derive(Debug, thiserror::Error)]
pub enum RecoveryError {
    #[error("{}: cannot read the recovery file: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a readable recovery file: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
    #[error(
        "{}: recovery file version {found}, this app reads version {supported} only (written by another Overshoot version)",
        path.display()
    )]
    Version {
        path: PathBuf,
        found: i64,
        supported: i64,
    },
    #[error("{}: the scene it holds is refused: {message}", path.display())]
    Scene { path: PathBuf, message: String },
    #[error("{}: cannot write the recovery file: {message}", path.display())]
    Write { path: PathBuf, message: String },
}

impl Snapshot {
    /// A snapshot of this process now, with `scene` and nothing else.
    pub fn new(scene: SceneState) -> Self {
        Self {
            format: FORMAT.to_string(),
            version: VERSION,
            saved_unix_ms: now_unix_ms(),
            pid: std::process::id(),
            scene,
            recording: None,
            fit: None,
            diagnosis: None,
        }
    }

    /// The file's text.
    pub fn to_text(&self, path: &Path) -> Result<String, RecoveryError> {
        toml::to_string(self)
            .map(|body| format!("{HEADER}{body}"))
            .map_err(|e| RecoveryError::Write {
                path: path.to_path_buf(),
                message: format!("cannot encode it as TOML: {e}"),
            })
    }
}

/// Milliseconds since 1970-01-01 UTC (0 if the clock is before it).
pub fn now_unix_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// Parse and check recovery file text; `path` is for messages.
pub fn parse(text: &str, path: &Path) -> Result<Recovered, RecoveryError> {
    let corrupt = |message: String| RecoveryError::Corrupt {
        path: path.to_path_buf(),
        message,
    };
    #[derive(Deserialize)]
    struct Probe {
        format: Option<String>,
        version: Option<i64>,
    }
    let probe: Probe = toml::from_str(text).map_err(|e| corrupt(e.to_string()))?;
    match probe.format.as_deref() {
        Some(FORMAT) => {}
        Some(other) => {
            return Err(corrupt(format!(
                "`format = \"{other}\"`, expected \"{FORMAT}\""
            )));
        }
        None => return Err(corrupt(format!("no `format = \"{FORMAT}\"` key"))),
    }
    match probe.version {
        Some(VERSION) => {}
        Some(found) => {
            return Err(RecoveryError::Version {
                path: path.to_path_buf(),
                found,
                supported: VERSION,
            });
        }
        None => return Err(corrupt("no `version` key".to_string())),
    }
    let snapshot: Snapshot = toml::from_str(text).map_err(|e| corrupt(e.to_string()))?;
    let scene =
        Scene::from_toml_str(&snapshot.scene.toml, path).map_err(|e| RecoveryError::Scene {
            path: path.to_path_buf(),
            message: format!("{e} (lines counted within the scene text)"),
        })?;
    Ok(Recovered {
        path: path.to_path_buf(),
        snapshot,
        scene,
    })
}

/// Read and check the recovery file at `path`.
pub fn read(path: &Path) -> Result<Recovered, RecoveryError> {
    let text = std::fs::read_to_string(path).map_err(|source| RecoveryError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Write `snapshot` to `path` atomically, creating its folder.
pub fn write(path: &Path, snapshot: &Snapshot) -> Result<(), RecoveryError> {
    let text = snapshot.to_text(path)?;
    let error = |message: String| RecoveryError::Write {
        path: path.to_path_buf(),
        message,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| error(format!("cannot create {}: {e}", dir.display())))?;
    }
    write_atomic(path, text.as_bytes()).map_err(|e| error(e.to_string()))
}

/// Remove the recovery file at `path`; a file already gone is no error.
pub fn remove(path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// Move a file that could not be used out of the way, never deleting it:
/// `recovery.toml` → `recovery.toml.bad` (`.bad.2`, `.bad.3`, … when taken).
/// Returns where it went.
pub fn move_aside(path: &Path) -> std::io::Result<PathBuf> {
    let mut name = path.as_os_str().to_owned();
    name.push(".bad");
    let first = PathBuf::from(name);
    let mut target = first.clone();
    let mut n = 2;
    while target.exists() {
        let mut name = first.clone().into_os_string();
        name.push(format!(".{n}"));
        target = PathBuf::from(name);
        n += 1;
    }
    std::fs::rename(path, &target)?;
    Ok(target)
}

/// Whether the process that wrote `snapshot` is still running this same
/// program, i.e. the file is another open window's, not a crash's (Linux:
/// `/proc/PID/exe` is this executable; elsewhere: false).
pub fn writer_is_running(snapshot: &Snapshot) -> bool {
    if snapshot.pid == std::process::id() {
        return false;
    }
    let Ok(exe) = std::env::current_exe() else {
        return false;
    };
    std::fs::read_link(format!("/proc/{}/exe", snapshot.pid)).is_ok_and(|p| p == exe)
}

/// The recovery folder from this process's environment (`None`: no
/// folder can be named, e.g. no `HOME`).
pub fn default_dir() -> Option<PathBuf> {
    dir_from_env(|name| std::env::var_os(name))
}

/// The recovery folder from the variables `var` gives: `$OVERSHOOT_RECOVERY_DIR`,
/// else `$XDG_STATE_HOME/overshoot` (an absolute path only, as the XDG
/// specification asks), else `$HOME/.local/state/overshoot`.
pub fn dir_from_env(var: impl Fn(&str) -> Option<OsString>) -> Option<PathBuf> {
    let set = |name: &str| var(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(dir) = set(DIR_ENV) {
        return Some(dir);
    }
    if let Some(state) = set("XDG_STATE_HOME").filter(|p| p.is_absolute()) {
        return Some(state.join("overshoot"));
    }
    set("HOME").map(|home| home.join(".local/state/overshoot"))
}

#[cfg(test)]
#[path = "file_tests.rs"]
mod tests;
