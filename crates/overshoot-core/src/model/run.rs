//! [`run_forward`]: the one place where a scene becomes a run.
//!
//! Steps: mesh (the request's, or the scene's own: its Gmsh import or the
//! built-in eye at the preset) → `EyeGeometry` → `fsi::from_scene`
//! parameters → overrides → the model's stepper (full or reduced) → run
//! with progress, cancel and a field-frame sink. Failures before the first
//! step are errors; a run stopped later (cancelled, diverged) returns what
//! it computed with [`RunEnd`] saying why, so a viewer can still show it.

use std::sync::Arc;
use std::time::Instant;

use crate::fsi::reduced::{ReducedOptions, ReducedSolver};
use crate::fsi::{
    FieldFrame, FsiError, FsiOutput, FsiParams, FsiSolver, RotationProfile, RunControl,
};
use crate::geometry::EyeGeometry;
use crate::mesh::{TriMesh, mesh_for_scene};
use crate::progress::Progress;
use crate::scene::Scene;

use super::error::ModelError;
use super::motion::Motion;
use super::request::{ForwardRequest, ModelKind};

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunEnd {
    Complete,
    Cancelled {
        t_s: f64,
    },
    /// Stopped by the solver (e.g. diverged at t/step/region), with its message.
    Failed {
        message: String,
    },
}

/// A finished (or stopped) forward run.
pub struct ForwardRun {
    pub mesh: Arc<TriMesh>,
    /// The parameters the solver ran with (overrides applied).
    pub params: FsiParams,
    /// Histories (lens pose, probes, energy, forces) and statistics.
    pub output: FsiOutput,
    pub end: RunEnd,
    pub model: ModelKind,
    /// Dimension of the reduced model (`None` for a full run).
    pub reduced_dimension: Option<usize>,
    /// End of the nominal rotation (the scene's profile, before overrides), s.
    pub t_stop_s: f64,
    /// Nominal target angle Θ of the rotation (rad).
    pub target_rad: f64,
    /// Wall time of set-up and run (s).
    pub wall_s: f64,
}

impl ForwardRun {
    /// Lens pose (optics' convention) and globe angle of the run.
    pub fn motion(&self) -> Result<Motion, ModelError> {
        Motion::from_output(
            &self.output,
            &self.params.rotation,
            self.target_rad,
            self.t_stop_s,
            format!(
                "fsi {} model, {} unknowns{}",
                self.model.label(),
                self.output.stats.n_unknowns,
                self.reduced_dimension
                    .map_or(String::new(), |r| format!(", reduced to {r}"))
            ),
        )
    }

    /// `Ok(())` for a complete run; the stop reason as an error otherwise.
    pub fn completed(&self) -> Result<(), ModelError> {
        match &self.end {
            RunEnd::Complete => Ok(()),
            RunEnd::Cancelled { t_s } => Err(ModelError::Cancelled { t_s: *t_s }),
            RunEnd::Failed { message } => Err(ModelError::Stopped(message.clone())),
        }
    }
}

/// Nominal stop time and target angle of a scene's rotation profile.
pub fn nominal_rotation(profile: &RotationProfile) -> (f64, f64) {
    let t_stop = profile.end_s();
    (t_stop, profile.angle_rad(t_stop))
}

/// The parameters of `request` on `mesh` (overrides applied), and the
/// nominal stop time and target angle.
pub fn params_for(
    request: &ForwardRequest,
    mesh: &TriMesh,
) -> Result<(FsiParams, f64, f64), ModelError> {
    let geometry = EyeGeometry::from_scene(&request.scene)?;
    let mut params = crate::fsi::from_scene::params_from_scene(
        &request.scene,
        mesh,
        &geometry,
        request.scene_dir.as_deref(),
    )?;
    let (t_stop_s, target_rad) = match &request.scene.rotation {
        crate::scene::RotationParams::Trapezoidal { angle, .. } => {
            (params.rotation.end_s(), angle.si())
        }
        crate::scene::RotationParams::Measured { .. } => nominal_rotation(&params.rotation),
    };
    request.overrides.apply(&mut params)?;
    params.rotation = super::effects::effective_rotation(
        &params.rotation,
        &request.scene.effects,
        params.time.end_s,
    )?;
    Ok((params, t_stop_s, target_rad))
}

/// The mesh of a request: the one given, or the scene's own.
pub fn mesh_for(request: &ForwardRequest, progress: &Progress) -> Result<Arc<TriMesh>, ModelError> {
    if let Some(m) = &request.mesh {
        return Ok(m.clone());
    }
    let preset = request
        .overrides
        .preset
        .unwrap_or(request.scene.mesh.preset);
    let dir = request
        .scene_dir
        .clone()
        .unwrap_or_else(|| std::path::PathBuf::from("."));
    Ok(Arc::new(mesh_for_scene(
        &request.scene,
        &dir,
        preset,
        progress,
    )?))
}

/// The full solver or the reduced-order model behind one run.
enum Stepper {
    Full(Box<FsiSolver>),
    Reduced(Box<ReducedSolver>),
}

impl Stepper {
    fn build(mesh: &TriMesh, params: &FsiParams, model: &ModelKind) -> Result<Self, FsiError> {
        Ok(match model {
            ModelKind::Full => Self::Full(Box::new(FsiSolver::new(mesh, params.clone())?)),
            ModelKind::Reduced {
                states_per_sequence,
            } => {
                let opts = ReducedOptions {
                    states_per_sequence: *states_per_sequence,
                    ..Default::default()
                };
                Self::Reduced(Box::new(ReducedSolver::new(mesh, params.clone(), &opts)?))
            }
        })
    }

    fn run(
        &mut self,
        control: &dyn RunControl,
        sink: &mut dyn FnMut(&FieldFrame),
    ) -> Result<(), FsiError> {
        match self {
            Self::Full(s) => s.run(control, sink).map(|_| ()),
            Self::Reduced(r) => r.run(control, Some(sink)).map(|_| ()),
        }
    }

    fn output(&self) -> &FsiOutput {
        match self {
            Self::Full(s) => &s.output,
            Self::Reduced(r) => r.output(),
        }
    }

    fn reduced_dimension(&self) -> Option<usize> {
        match self {
            Self::Full(_) => None,
            Self::Reduced(r) => Some(r.dimension()),
        }
    }
}

/// Builds and runs the model of `request`. `control` gets the stages
/// ("meshing", "assembling and factorising", "time stepping"), the
/// fraction of steps done, and is polled for cancel after every step;
/// `sink` receives every field frame. See the module doc for errors.
pub fn run_forward(
    request: &ForwardRequest,
    control: &dyn RunControl,
    sink: &mut dyn FnMut(&FieldFrame),
) -> Result<ForwardRun, ModelError> {
    let clock = Instant::now();
    control.stage("meshing");
    let mesh = mesh_for(request, &Progress::none())?;
    let (params, t_stop_s, target_rad) = params_for(request, &mesh)?;
    control.stage(match request.model {
        ModelKind::Full => "assembling and factorising",
        ModelKind::Reduced { .. } => "assembling, factorising and building the reduced basis",
    });
    let mut stepper = Stepper::build(&mesh, &params, &request.model)?;
    if control.cancelled() {
        return Err(ModelError::Cancelled { t_s: 0.0 });
    }
    control.stage("time stepping");
    let end = match stepper.run(control, sink) {
        Ok(()) => RunEnd::Complete,
        Err(FsiError::Cancelled { t_s, .. }) => RunEnd::Cancelled { t_s },
        Err(e) => RunEnd::Failed {
            message: e.to_string(),
        },
    };
    Ok(ForwardRun {
        output: stepper.output().clone(),
        reduced_dimension: stepper.reduced_dimension(),
        mesh,
        params,
        end,
        model: request.model.clone(),
        t_stop_s,
        target_rad,
        wall_s: clock.elapsed().as_secs_f64(),
    })
}

/// Convenience for scripts and tests: the full model of `scene` with
/// `request` defaults, no progress, no frames; a stopped run is an error.
pub fn run_scene(scene: &Scene) -> Result<ForwardRun, ModelError> {
    let run = run_forward(
        &ForwardRequest::new(scene.clone()),
        &crate::fsi::NoControl,
        &mut |_| {},
    )?;
    run.completed()?;
    Ok(run)
}
