//! # recovery: nothing lost when the app dies
//!
//! The app autosaves its workspace to a recovery file a few seconds at
//! most after each change, and a clean exit removes the file. A file found
//! at the next start was therefore left by a crash or a `kill -9`: the app
//! offers to restore it.
//!
//! - [`file`]: the versioned file (`recovery.toml`: the scene's full TOML,
//!   whether it was dirty, its path; the open recording's path and metadata
//!   overrides; fit and diagnosis results as their JSON), its folder
//!   (`$OVERSHOOT_RECOVERY_DIR`, `$XDG_STATE_HOME/overshoot` or
//!   `~/.local/state/overshoot`), the atomic write, the checks on reading
//!   and moving a bad file aside (`recovery.toml.bad`; never deleted).
//! - [`autosave`]: the debounce (a write only after a change, at most one
//!   every 2 s) and the writer thread, so the UI thread never waits for the
//!   disk.
//! - [`offer`]: the modal "Restore unsaved work from <time>?".
//! - [`test_hooks`]: environment variables that let the kill test drive the
//!   real binary (test-only).
//!
//! What the app saves and how it restores is in `app/recovery.rs` (it
//! reads the app's private state). Not saved: the mesh, the simulation run
//! and the fast model (re-made from the scene), the analysis (redone from
//! the recording).

pub mod autosave;
pub mod file;
pub mod offer;
pub mod test_hooks;

pub use autosave::Autosave;
pub use file::{Recovered, RecoveryError, Snapshot};
pub use test_hooks::TestHooks;
