//! Plain-data outputs of a run, and the run-control trait (progress, cancel).

use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

/// Progress reporting and cooperative cancellation.
pub trait RunControl {
    /// Called after every step with the fraction done (0..=1) and time (s).
    fn progress(&self, _fraction: f64, _t_s: f64) {}
    /// Polled after every step; `true` stops the run with `FsiError::Cancelled`.
    fn cancelled(&self) -> bool {
        false
    }
    /// Called when a run enters a new stage of its set-up or run
    /// ("meshing", "assembling and factorising", "time stepping").
    fn stage(&self, _label: &str) {}
}

/// No progress output, never cancelled.
pub struct NoControl;
impl RunControl for NoControl {}

/// A bare cancel flag (e.g. shared with the GUI).
impl RunControl for AtomicBool {
    fn cancelled(&self) -> bool {
        self.load(Ordering::Relaxed)
    }
}

/// Energy budget of one step (J per metre of depth; 2D model).
///
/// `residual = ΔE_kin + ΔE_el + Σ dissipated − Σ supplied` over
/// [`flows`](Self::flows) is zero up to round-off for θ = 1/2; for θ > 1/2
/// it is the numerical dissipation of the scheme (≥ 0).
///
/// The full solver lists its core flows first — `viscous_j` (fluid
/// viscosity), `damping_j` (Kelvin–Voigt), `body_work_j` (the rotating
/// frame's Euler, centrifugal and Coriolis loads: how the rotating wall
/// drives the contents), `wall_work_j` (prescribed-velocity boundaries,
/// from their reaction forces), `convection_j` (kinetic energy carried
/// out by explicit convection) — then one flow per active term that
/// supplies work (`fsi::terms`, e.g. `gravity_work_j`), in registry order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyStep {
    pub t_s: f64,
    /// Kinetic energy ½ ρ|v|² (relative to the rotating frame) at the step end.
    pub kinetic_j: f64,
    /// Elastic energy (shear + volumetric + stored terms) at the step end.
    pub elastic_j: f64,
    /// Every energy flow of the step, in a fixed order per run.
    pub flows: Vec<EnergyFlow>,
    /// Closure error of the budget (see the type doc).
    pub residual_j: f64,
}

/// One flow of a step's energy budget (J/m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnergyFlow {
    /// Column name, e.g. `viscous_j`.
    pub name: std::borrow::Cow<'static, str>,
    pub work_j: f64,
    pub kind: FlowKind,
}

/// Whether a flow leaves or enters the mechanical energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FlowKind {
    /// Dissipated or carried out (adds to the residual).
    Dissipated,
    /// Work done on the system (subtracts from the residual).
    Supplied,
}

impl EnergyFlow {
    pub fn dissipated(name: &'static str, work_j: f64) -> Self {
        Self {
            name: name.into(),
            work_j,
            kind: FlowKind::Dissipated,
        }
    }

    pub fn supplied(name: &'static str, work_j: f64) -> Self {
        Self {
            name: name.into(),
            work_j,
            kind: FlowKind::Supplied,
        }
    }
}

impl EnergyStep {
    /// The step's budget: energies at its end, the start's `(kinetic,
    /// elastic)` and its flows; the residual summed in the flows' order.
    pub fn close(
        t_s: f64,
        (kinetic_j, elastic_j): (f64, f64),
        (kinetic0_j, elastic0_j): (f64, f64),
        flows: Vec<EnergyFlow>,
    ) -> Self {
        let mut residual_j = (kinetic_j - kinetic0_j) + (elastic_j - elastic0_j);
        for f in &flows {
            match f.kind {
                FlowKind::Dissipated => residual_j += f.work_j,
                FlowKind::Supplied => residual_j -= f.work_j,
            }
        }
        Self {
            t_s,
            kinetic_j,
            elastic_j,
            flows,
            residual_j,
        }
    }

    /// The flow of this name (J/m), 0 when the run has none.
    pub fn flow_j(&self, name: &str) -> f64 {
        self.flows
            .iter()
            .find(|f| f.name == name)
            .map_or(0.0, |f| f.work_j)
    }

    /// The work supplied this step by every supplied flow (J/m).
    pub fn supplied_j(&self) -> f64 {
        self.flows
            .iter()
            .filter(|f| f.kind == FlowKind::Supplied)
            .map(|f| f.work_j)
            .sum()
    }
}

/// Lens pose relative to the eye at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LensPose {
    pub t_s: f64,
    /// Displacement of the pivot D perpendicular to the optical axis (mm).
    pub dec_mm: f64,
    /// Displacement of D along the optical axis (mm).
    pub axial_mm: f64,
    /// Rotation of the best-fit rigid motion (deg, counter-clockwise).
    pub tilt_deg: f64,
}

impl LensPose {
    /// Decentration along the eye's **+x** (mm), the convention of the
    /// optics (`optics::pose`: `EyePose.lens.decentration_m`). `dec_mm` is
    /// measured along the optical axis turned by +90°, which for the eye's
    /// axis +y is −x, so this is `−dec_mm`. Every conversion from the
    /// solver's pose to the optics goes through here.
    pub fn dec_plus_x_mm(&self) -> f64 {
        solver_dec_to_plus_x_mm(self.dec_mm)
    }
}

/// The solver's decentration (mm, axis turned by +90°: −x of the eye) as
/// the optics' decentration along +x (see [`LensPose::dec_plus_x_mm`]).
pub fn solver_dec_to_plus_x_mm(dec_mm: f64) -> f64 {
    -dec_mm
}

/// Displacement and velocity at a probe at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProbeSample {
    pub t_s: f64,
    pub u_m: [f64; 2],
    pub v_m_s: [f64; 2],
}

/// History of one probe.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProbeHistory {
    pub name: String,
    pub position_m: [f64; 2],
    pub samples: Vec<ProbeSample>,
}

/// Fluid force on a tagged boundary at one time (N per metre of depth).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    pub t_s: f64,
    pub drag_n_per_m: f64,
    pub lift_n_per_m: f64,
}

/// Force history on one boundary set.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForceHistory {
    pub boundary: String,
    pub samples: Vec<ForceSample>,
}

/// Nodal fields at one output time (mesh vertices only, P2 values there).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FieldFrame {
    pub t_s: f64,
    /// Globe angle θ(t) (rad) — world_from_eye rotation.
    pub globe_angle_rad: f64,
    pub displacement_m: Vec<[f64; 2]>,
    pub velocity_m_s: Vec<[f64; 2]>,
    /// Pressure perturbation (Pa) per vertex (fluid group if present, else
    /// the first solid group touching the vertex); total fluid pressure is
    /// `iop_pa + this`.
    pub pressure_pa: Vec<f64>,
}

/// Counters and timings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    pub n_unknowns: usize,
    pub n_velocity_dofs: usize,
    pub n_pressure_dofs: usize,
    pub steps: usize,
    pub factorisations: usize,
    pub assemble_s: f64,
    pub factor_s: f64,
    pub step_s: f64,
    pub total_s: f64,
    /// Stored entries of the sparse factors (L for LDLᵀ, L + U for LU).
    #[serde(default)]
    pub factor_entries: usize,
    /// Iterative-refinement steps the LDLᵀ solves needed.
    #[serde(default)]
    pub refinement_steps: usize,
    /// Dimension of the reduced-order model ([`super::reduced`]); 0 for a
    /// full finite-element run.
    #[serde(default)]
    pub reduced_dimension: usize,
    /// Wall time to build the reduced basis and operators (s); 0 for a
    /// full run.
    #[serde(default)]
    pub basis_s: f64,
    /// Newton corrections of the St. Venant–Kirchhoff remainder (all
    /// steps); 0 with the switch off.
    #[serde(default)]
    pub newton_corrections: usize,
    /// Factorisations that (re)built the SVK tangent (counted in
    /// `factorisations` too).
    #[serde(default)]
    pub tangent_factorisations: usize,
}

/// Everything a run produces except field frames (streamed to a sink).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FsiOutput {
    pub energy: Vec<EnergyStep>,
    pub probes: Vec<ProbeHistory>,
    pub lens_pose: Vec<LensPose>,
    pub forces: Vec<ForceHistory>,
    pub stats: RunStats,
}

impl FsiOutput {
    /// Largest |residual| of the energy budget relative to the largest energy level.
    pub fn energy_closure(&self) -> f64 {
        let scale = self
            .energy
            .iter()
            .map(|e| e.kinetic_j + e.elastic_j)
            .fold(0.0, f64::max)
            .max(1e-300);
        self.energy
            .iter()
            .map(|e| e.residual_j.abs())
            .fold(0.0, f64::max)
            / scale
    }
}

#[cfg(test)]
mod pose_sign_tests {
    use crate::fsi::rotation::RotationProfile;
    use crate::fsi::solver::FsiSolver;
    use crate::verification::eye_checks;

    /// The solver's `dec_mm` is along the optical axis turned by +90° (−x of
    /// the eye); `dec_plus_x_mm` — what the optics, synth and purkinje-trace
    /// use — is along +x. A lens shifted by +1 µm in x must read +0.001 mm.
    #[test]
    fn a_lens_shifted_along_plus_x_has_positive_optics_decentration() {
        let mesh = eye_checks::toy_eye_mesh(8);
        let params = eye_checks::toy_eye_params(
            eye_checks::lens_material(),
            RotationProfile::None,
            1e-3,
            0.5,
        );
        let mut s = FsiSolver::new(&mesh, params).unwrap();
        let n_v = s.ops.n_v;
        for d in 0..n_v {
            s.state.u[d] = 1e-6;
        }
        s.record();
        let pose = *s.output.lens_pose.last().unwrap();
        assert!((pose.dec_plus_x_mm() - 1e-3).abs() < 1e-12, "{pose:?}");
        assert!((pose.dec_mm + 1e-3).abs() < 1e-12, "{pose:?}");
        assert!(pose.tilt_deg.abs() < 1e-9);
    }
}
