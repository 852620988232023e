//! The serde image of a case file (`format = 1`), exactly as written:
//! dimensioned values are [`Quantity`] strings with units, names are the
//! mesh's region and boundary tags. [`super::build`] turns it into solver
//! parameters; nothing here checks names or ranges.
//!
//! ```toml
//! format = 1
//! name = "Turek–Hron CFD1"
//! [mesh]               # source = "turek_hron_channel" | "disc" | "rectangle" | "toy_eye" | "gmsh"
//! [regions.<tag>]      # material = "fluid" | "solid" | "rigid"
//! [boundaries.<tag>]   # condition = "no_slip" | "velocity" | "moving_wall" | "traction_free" | "interface"
//! [rotation]           # profile = "none" | "constant" | "trapezoidal" | "csv"
//! [time]               # mode = "transient" | "steady" | "steady_fsi"
//! [physics]            # convection, iop, rotation centre, energy guard
//! [[probes]]  [[forces]]  [[references]]  [lens]  [damping]
//! ```

use std::collections::BTreeMap;

use serde::Deserialize;

use super::units::{Acceleration, Area, Velocity};
use crate::scene::quantity::{
    Angle, AngularAcceleration, AngularVelocity, Density, Length, Pressure, Quantity, Time,
    Viscosity,
};

/// The whole file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    pub format: i64,
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub mesh: MeshSpec,
    pub regions: BTreeMap<String, RegionSpec>,
    pub boundaries: BTreeMap<String, BoundarySpec>,
    #[serde(default)]
    pub rotation: RotationSpec,
    pub time: TimeSpec,
    #[serde(default)]
    pub physics: PhysicsSpec,
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    #[serde(default)]
    pub forces: Vec<ForceSpec>,
    #[serde(default)]
    pub references: Vec<ReferenceSpec>,
    pub lens: Option<LensSpec>,
    pub damping: Option<DampingSpec>,
}

/// A point `[x, y]`.
pub type PointSpec = [Quantity<Length>; 2];

/// Where the mesh comes from. Every source may list circles onto which the
/// P2 mid-edge nodes of a boundary are moved (curved walls).
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum MeshSpec {
    /// The Turek–Hron channel mesher (`verification::channel_mesh`):
    /// regions `fluid` (+ `bar` with `with_bar`), boundaries `inlet`,
    /// `outlet`, `walls`, `cylinder`, `bar`.
    TurekHronChannel {
        body_spacing: Quantity<Length>,
        wall_spacing: Quantity<Length>,
        max_cell_area: Quantity<Area>,
        with_bar: bool,
        #[serde(default)]
        curved: Vec<CircleSpec>,
    },
    /// Ring disc centred at the origin (spin-up): region `region` (default
    /// `disc`), boundary `wall`.
    Disc {
        radius: Quantity<Length>,
        rings: usize,
        grading: f64,
        #[serde(default)]
        curved: Vec<CircleSpec>,
    },
    /// The Turek–Hron flag alone (CSM tests,
    /// `verification::turek_hron_csm`): `cells_x × cells_y` cells,
    /// region `flag`, boundaries `bottom`, `right`, `top`, `left` (the
    /// cylinder arc, to be clamped); tip point A = (0.6, 0.2) m.
    TurekHronFlag { cells_x: usize, cells_y: usize },
    /// Structured rectangle `[0, width] × [0, height]`, region `domain`,
    /// boundaries `bottom`, `right`, `top`, `left`.
    Rectangle {
        width: Quantity<Length>,
        height: Quantity<Length>,
        cells_x: usize,
        cells_y: usize,
        #[serde(default)]
        curved: Vec<CircleSpec>,
    },
    /// The toy eye of `verification::eye_checks` (regions `vitreous`,
    /// `lens`, `sclera`, `zonules`; boundary `wall`).
    ToyEye {
        rings: usize,
        #[serde(default)]
        curved: Vec<CircleSpec>,
    },
    /// A Gmsh MSH 4.1 ASCII file (path relative to the case file); its
    /// physical names are the region and boundary tags.
    Gmsh {
        file: String,
        #[serde(default)]
        curved: Vec<CircleSpec>,
    },
}

impl MeshSpec {
    /// The circles of curved boundaries.
    pub fn curved(&self) -> &[CircleSpec] {
        match self {
            Self::TurekHronFlag { .. } => &[],
            Self::TurekHronChannel { curved, .. }
            | Self::Disc { curved, .. }
            | Self::Rectangle { curved, .. }
            | Self::ToyEye { curved, .. }
            | Self::Gmsh { curved, .. } => curved,
        }
    }
}

/// A boundary whose P2 mid-edge nodes lie on a circle.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    pub boundary: String,
    pub centre: PointSpec,
    pub radius: Quantity<Length>,
}

/// Constitutive model of one region.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "material", rename_all = "snake_case", deny_unknown_fields)]
pub enum RegionSpec {
    Fluid {
        density: Quantity<Density>,
        viscosity: Quantity<Viscosity>,
        /// Shear modulus of the fluid as a Kelvin–Voigt gel
        /// (`fsi::terms::gel`); none (a Newtonian liquid) by default.
        #[serde(default)]
        shear_modulus: Option<Quantity<Pressure>>,
    },
    Solid {
        young_modulus: Quantity<Pressure>,
        poisson_ratio: f64,
        density: Quantity<Density>,
        /// Resting fibre tension along each connected band of the region
        /// (`fsi::prestress`); none by default.
        #[serde(default)]
        pretension: Option<Quantity<Pressure>>,
    },
    Rigid,
}

/// Spatial profile of a prescribed velocity.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ProfileSpec {
    Parabolic,
    Uniform,
}

/// Condition on one tagged boundary (every mesh boundary needs one).
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "condition", rename_all = "snake_case", deny_unknown_fields)]
pub enum BoundarySpec {
    /// v = 0 relative to the (rotating) frame.
    NoSlip,
    /// Prescribed inflow: parabolic (give `mean` or `peak` = 1.5 mean) or
    /// uniform (give `mean`), along the unit `direction`, ramped in over `ramp`.
    Velocity {
        profile: ProfileSpec,
        mean: Option<Quantity<Velocity>>,
        peak: Option<Quantity<Velocity>>,
        direction: [f64; 2],
        #[serde(default)]
        ramp: Option<Quantity<Time>>,
    },
    /// A wall sliding with the uniform velocity `velocity` (e.g. a cavity lid).
    MovingWall {
        velocity: [Quantity<Velocity>; 2],
        #[serde(default)]
        ramp: Option<Quantity<Time>>,
    },
    /// Zero traction (natural outflow).
    TractionFree,
    /// Nothing prescribed: a fluid–solid interface (coupled by the weak
    /// form), an internal tag, or the outside of a rigid region (fixed anyway).
    Interface,
}

/// Rotation of the frame.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum RotationSpec {
    #[default]
    None,
    Constant {
        angular_velocity: Quantity<AngularVelocity>,
    },
    Trapezoidal {
        angle: Quantity<Angle>,
        peak_velocity: Quantity<AngularVelocity>,
        acceleration: Quantity<AngularAcceleration>,
        deceleration: Quantity<AngularAcceleration>,
        #[serde(default)]
        start_time: Option<Quantity<Time>>,
    },
    /// CSV `t_s, value` (path relative to the case file); `column` is
    /// `angle_deg` or `angular_velocity_deg_s`.
    Csv { file: String, column: CsvColumnSpec },
}

/// What the second CSV column holds.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CsvColumnSpec {
    AngleDeg,
    AngularVelocityDegS,
}

/// Time stepping, a steady Newton solve (fluid-only cases, CFD1/CFD2), or
/// a steady FSI fixed point (fluid + elastic solids, FSI1).
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeSpec {
    Transient {
        step: Quantity<Time>,
        end: Quantity<Time>,
        output_interval: Quantity<Time>,
        #[serde(default = "half")]
        theta: f64,
    },
    Steady {
        #[serde(default = "thirty")]
        max_iterations: usize,
        /// Newton stops when max |δv| < tolerance · max |v|.
        #[serde(default = "newton_tol")]
        tolerance: f64,
    },
    /// Steady fluid–structure state by the mesh-update fixed point of
    /// `fsi::steady_fsi` (FSI1): the fluid sees the deformed solid.
    SteadyFsi {
        /// Fixed-point iterations at most.
        #[serde(default = "forty")]
        max_iterations: usize,
        /// Stop when the solid displacement changes by less than this
        /// fraction of its maximum.
        #[serde(default = "fsi_tol")]
        tolerance: f64,
        /// First relaxation factor (Aitken adapts it).
        #[serde(default = "half")]
        relaxation: f64,
        #[serde(default = "thirty")]
        newton_max_iterations: usize,
        #[serde(default = "newton_tol")]
        newton_tolerance: f64,
    },
}

fn forty() -> usize {
    40
}
fn fsi_tol() -> f64 {
    1e-6
}

fn half() -> f64 {
    0.5
}
fn thirty() -> usize {
    30
}
fn newton_tol() -> f64 {
    1e-10
}

/// Switches and constants of the model.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSpec {
    #[serde(default)]
    pub convection: bool,
    #[serde(default = "zero_pa")]
    pub iop: Quantity<Pressure>,
    #[serde(default = "origin")]
    pub rotation_centre: PointSpec,
    #[serde(default = "ten")]
    pub energy_growth_limit: f64,
    /// Sparse factorisation of the transient step matrix: "ldlt" or "lu".
    #[serde(default)]
    pub linear_solver: crate::fem::LinearSolverKind,
    /// St. Venant–Kirchhoff solids (`F = I + ∇u`) instead of linear ones.
    #[serde(default)]
    pub geometric_nonlinearity: bool,
    /// Uniform gravity in the lab frame, `[gx, gy]` (none by default).
    #[serde(default)]
    pub gravity: Option<[Quantity<Acceleration>; 2]>,
    /// Time over which gravity is switched on (cosine ramp; 0 = at once).
    #[serde(default = "zero_s")]
    pub gravity_ramp: Quantity<Time>,
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        Self {
            convection: false,
            iop: zero_pa(),
            rotation_centre: origin(),
            energy_growth_limit: ten(),
            linear_solver: crate::fem::LinearSolverKind::default(),
            geometric_nonlinearity: false,
            gravity: None,
            gravity_ramp: zero_s(),
        }
    }
}

fn zero_s() -> Quantity<Time> {
    Quantity::from_si(0.0)
}
fn zero_pa() -> Quantity<Pressure> {
    Quantity::from_si(0.0)
}
fn origin() -> PointSpec {
    [Quantity::from_si(0.0), Quantity::from_si(0.0)]
}
fn ten() -> f64 {
    10.0
}

/// A named point whose displacement and velocity are recorded.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    pub name: String,
    pub position: PointSpec,
}

/// A named set of boundaries whose summed fluid force (drag x, lift y) is reported.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSpec {
    pub name: String,
    pub boundaries: Vec<String>,
}

/// A published value a result is compared against, e.g.
/// `quantity = "forces.body.drag_n_per_m"`, `value = 14.29`, `tolerance = 0.01`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    pub quantity: String,
    pub value: f64,
    /// Allowed relative deviation (0.01 = 1 %).
    pub tolerance: f64,
    #[serde(default)]
    pub source: String,
}

/// Which region is the lens and the pivot D of its pose.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LensSpec {
    pub region: String,
    pub pivot: PointSpec,
    pub optical_axis: [f64; 2],
}

/// Kelvin–Voigt damping C(t) in the listed regions.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    pub regions: Vec<String>,
    pub points: Vec<DampingPointSpec>,
    #[serde(default = "half")]
    pub level_tolerance: f64,
}

/// One control point of C(t).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingPointSpec {
    pub time: Quantity<Time>,
    pub value: Quantity<Viscosity>,
}
