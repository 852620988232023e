//! Everything a panel can ask the app to do. Panels push commands; the app
//! applies them in one place ([`crate::app::OvershootApp`]), after the UI of
//! the frame has run, so no panel mutates shared state directly.

use crate::experiment_view::open_dialog::RecordingKind;
use overshoot_core::scene::Scene;
use std::path::PathBuf;

/// How the mesh view colours triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ColorMode {
    /// One colour per region (cornea, lens, vitreous, ...).
    #[default]
    Region,
    /// Element quality (equiangular skew), 0 (degenerate) to 1 (equilateral).
    Quality,
    /// |u| of the simulated frame under the timeline cursor (solids).
    Displacement,
    /// |v| relative to the eye of the simulated frame.
    Velocity,
    /// Pressure perturbation from the IOP of the simulated frame.
    Pressure,
    /// Von Mises stress of the simulated frame (per element).
    VonMises,
}

impl ColorMode {
    /// Whether the colours come from a simulated frame.
    pub fn is_field(self) -> bool {
        !matches!(self, ColorMode::Region | ColorMode::Quality)
    }
}

#[derive(Clone, Debug)]
pub enum Command {
    /// Replace the scene by an already validated one; `change` says what changed
    /// (e.g. `geometry.lens_thickness = 7 mm`), for the status line.
    SetScene { scene: Box<Scene>, change: String },
    /// Start over from the built-in porcine scene.
    NewDefaultScene,
    /// Ask for a scene file with a dialog, then open it.
    OpenSceneDialog,
    /// Open this scene file.
    OpenScene(PathBuf),
    /// Save to the current file (asks for one when the scene has none).
    SaveScene,
    /// Ask for a file with a dialog, then save there.
    SaveSceneAsDialog,
    /// Save to this file.
    SaveSceneTo(PathBuf),
    /// Forget the recent files list.
    ClearRecentFiles,
    /// Mesh the current scene again.
    Remesh,
    /// Stop the running remesh (the last mesh stays shown).
    CancelRemesh,
    /// Dismiss the status message.
    DismissMessage,
    /// Run a command that would replace an edited, unsaved scene, after the
    /// user agreed to lose the edits.
    DiscardChangesAnd(Box<Command>),
    /// Keep the edited scene: forget the command that asked to replace it.
    KeepEditing,
    /// Go back to the scene before the last `SetScene` (Ctrl+Z).
    UndoScene,
    /// Run, cancel, scrub or play the simulation.
    Simulation(crate::simulation::SimCommand),
    /// Ask for a recording (a file, or a folder of frames) with a dialog, then open it.
    OpenRecordingDialog(RecordingKind),
    /// Open this recording in the Experiment tab.
    OpenRecording(PathBuf),
    /// Answer the offer to restore the recovery file found at start.
    AnswerRecovery(crate::recovery::offer::Answer),
    /// Close the notice that the recovery file could not be used.
    DismissRecoveryNotice,
    /// Ask for a features file (`features.json`) with a dialog, then load
    /// it as the Fit panel's target.
    OpenFeaturesDialog,
    /// Load this features file as the Fit panel's target.
    OpenFeatures(PathBuf),
}
