//! What the forward model runs: a scene, overrides, and which model.

use std::path::PathBuf;
use std::sync::Arc;

use crate::fsi::{FsiParams, RotationProfile};
use crate::mesh::TriMesh;
use crate::scene::{MeshPreset, Scene};

use super::error::ModelError;

/// Which discretisation produces the histories.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelKind {
    /// The monolithic finite-element solver (`fsi::FsiSolver`).
    Full,
    /// The reduced-order model of linear runs (`fsi::reduced`) with this
    /// many Krylov states per sequence; refused (by name) for what it
    /// cannot represent (convection, geometric nonlinearity, gravity, ...).
    Reduced { states_per_sequence: usize },
}

impl ModelKind {
    /// A short label for reports ("full", "reduced 24").
    pub fn label(&self) -> String {
        match self {
            Self::Full => "full".into(),
            Self::Reduced {
                states_per_sequence,
            } => format!("reduced {states_per_sequence}"),
        }
    }
}

/// Changes to the scene's run settings that do not belong in the scene
/// file (a shorter run, a time-step study, a synthetic stage overshoot).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForwardOverrides {
    /// Mesh preset when the model meshes the scene itself (`None`: the
    /// scene's `[mesh] preset`). Ignored when a mesh is given.
    pub preset: Option<MeshPreset>,
    /// End of the simulated span (s) instead of rotation + settling.
    pub end_s: Option<f64>,
    /// Time step (s) instead of the scene's.
    pub dt_s: Option<f64>,
    /// Explicit convection on/off instead of the scene's switch.
    pub convection: Option<bool>,
    /// The rotation actually fed to the solver (e.g. the trapezoid plus a
    /// stage overshoot); the nominal stop time and the globe's target angle
    /// stay the scene's.
    pub rotation: Option<RotationProfile>,
}

impl ForwardOverrides {
    /// Applies the overrides to parameters mapped from the scene.
    pub fn apply(&self, params: &mut FsiParams) -> Result<(), ModelError> {
        if let Some(d) = self.dt_s {
            if !(d.is_finite() && d > 0.0) {
                return Err(ModelError::BadOverride {
                    name: "dt_s",
                    value: d,
                    reason: "the time step must be finite and > 0".into(),
                });
            }
            params.time.dt_s = d;
            // the pose is written at most once per step
            params.time.output_interval_s = params.time.output_interval_s.max(d);
        }
        if let Some(e) = self.end_s {
            let dt = params.time.dt_s;
            if !(e.is_finite() && e >= dt) {
                return Err(ModelError::BadOverride {
                    name: "end_s",
                    value: e,
                    reason: format!("the simulated time must be at least one time step ({dt} s)"),
                });
            }
            params.time.end_s = e;
        }
        if let Some(c) = self.convection {
            params.convection = c;
        }
        if let Some(r) = &self.rotation {
            params.rotation = r.clone();
        }
        Ok(())
    }
}

/// Everything [`super::run_forward`] needs.
#[derive(Clone, Debug)]
pub struct ForwardRequest {
    pub scene: Scene,
    /// Resolves the files the scene names (measured rotation CSV, Gmsh
    /// mesh); `None` = the working directory.
    pub scene_dir: Option<PathBuf>,
    /// A mesh of `scene` already built (the GUI's); `None` = mesh it.
    pub mesh: Option<Arc<TriMesh>>,
    pub overrides: ForwardOverrides,
    pub model: ModelKind,
}

impl ForwardRequest {
    /// The full model of `scene` with no overrides.
    pub fn new(scene: Scene) -> Self {
        Self {
            scene,
            scene_dir: None,
            mesh: None,
            overrides: ForwardOverrides::default(),
            model: ModelKind::Full,
        }
    }
}
