//! One struct per panel, each with a `ui` method that draws from read-only
//! state and pushes [`crate::command::Command`]s.

pub mod menu_bar;
pub mod scene_editor;
pub mod status_bar;

pub use menu_bar::MenuBar;
pub use scene_editor::SceneEditor;
pub use status_bar::{Message, MessageLevel, StatusBar};
