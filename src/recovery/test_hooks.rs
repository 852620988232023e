//! Test-only hooks that let an integration test drive the real binary
//! without a mouse (`tests/recovery_kill.rs`). Read from the environment by
//! `main.rs` only; the in-process tests set [`TestHooks`] directly. Not a
//! user feature: unset in normal use, and nothing else reads them.
//!
//! - `OVERSHOOT_TEST_EDIT=key=value`: once, mid-session (the first frame
//!   after the first mesh is on screen), type
//!   `value` into the scene editor's field `key` (a dotted scene key, e.g.
//!   `geometry.lens_thickness=7.05`): the same parse, validation and
//!   `Command::SetScene` as the editor.
//! - `OVERSHOOT_TEST_RESTORE_TO=path`: answer the restore offer with
//!   Restore, write what was restored to `path` (JSON: the scene's TOML,
//!   dirty, scene path, Undo depth, the open recording, the status
//!   message), then close the
//!   window (a clean exit).

use std::path::PathBuf;

/// See the module doc.
pub const EDIT_ENV: &str = "OVERSHOOT_TEST_EDIT";
/// See the module doc.
pub const RESTORE_TO_ENV: &str = "OVERSHOOT_TEST_RESTORE_TO";

/// The hooks of one app (all off by default).
#[derive(Clone, Debug, Default)]
pub struct TestHooks {
    /// `(key, value)` to type into the scene editor once the first mesh is shown.
    pub edit: Option<(String, String)>,
    /// Auto-restore, write the restored state here, then close.
    pub restore_to: Option<PathBuf>,
}

impl TestHooks {
    /// The hooks the environment asks for; a malformed `OVERSHOOT_TEST_EDIT`
    /// is an error naming it.
    pub fn from_env() -> Result<Self, String> {
        let edit = match std::env::var(EDIT_ENV) {
            Ok(text) => match text.split_once('=') {
                Some((key, value)) if !key.trim().is_empty() => {
                    Some((key.trim().to_string(), value.to_string()))
                }
                _ => return Err(format!("{EDIT_ENV}={text}: expected key=value")),
            },
            Err(_) => None,
        };
        let restore_to = std::env::var_os(RESTORE_TO_ENV)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from);
        Ok(Self { edit, restore_to })
    }
}
