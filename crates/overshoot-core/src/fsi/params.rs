//! Plain, validated parameter structs of the FSI solver (SI units).
//!
//! The scene module maps scene files onto these; every field states its
//! unit and default. [`FsiParams::validate`] checks ranges and repeats the
//! allowed range in its error; [`FsiParams::validate_for_mesh`] checks that
//! every region and boundary named here exists in the mesh.

use serde::{Deserialize, Serialize};

pub use super::terms::gel::RegionGel;
pub use super::terms::gravity::Gravity;
pub use super::terms::pretension::RegionPrestress;

use super::rotation::RotationProfile;
use crate::fem::LinearSolverKind;
use crate::interp::Pchip;
use crate::mesh::TriMesh;

/// Constitutive model of one region.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Material {
    /// Newtonian incompressible fluid.
    Fluid {
        /// Density ρ (kg/m³), > 0.
        density_kg_m3: f64,
        /// Dynamic viscosity μ (Pa·s), > 0.
        viscosity_pa_s: f64,
    },
    /// Isotropic linear-elastic solid (plane strain), mixed u/p.
    Solid {
        /// Young's modulus E (Pa), > 0.
        young_pa: f64,
        /// Poisson's ratio ν, in [0, 0.5).
        poisson: f64,
        /// Density ρ (kg/m³), > 0.
        density_kg_m3: f64,
    },
    /// Moves rigidly with the rotating frame (velocity 0 relative to it).
    Rigid,
}

impl Material {
    /// Shear modulus G = E / (2(1 + ν)) and Lamé λ = E ν / ((1 + ν)(1 − 2ν)) (Pa).
    pub fn lame_pa(&self) -> Option<(f64, f64)> {
        match *self {
            Material::Solid {
                young_pa, poisson, ..
            } => Some((
                young_pa / (2.0 * (1.0 + poisson)),
                young_pa * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)),
            )),
            _ => None,
        }
    }
}

/// Material of the mesh region called `region`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionParams {
    pub region: String,
    pub material: Material,
}

/// Kelvin–Voigt damping: extra stress `σ_d = 2 C(t) ε(v)` in the listed
/// regions; C(t) (Pa·s) interpolates the control points monotonically (PCHIP)
/// and is held constant outside them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DampingParams {
    /// Regions that carry the damping (default: the zonules).
    pub regions: Vec<String>,
    /// Control points `(t_s, c_pa_s)`, times strictly increasing, C ≥ 0.
    pub control_points: Vec<(f64, f64)>,
    /// The matrix keeps a piecewise-constant level `C_k ≥ C(t)`; the
    /// remainder `C(t) − C_k ≤ 0` is explicit (on `v^n`), and the matrix is
    /// refactorised with `C_k = (1 + tol/2) C(t)` when `C(t) > C_k` or
    /// `C(t) < C_k/(1 + tol)`. The explicit part is then at most
    /// `tol/(1 + tol)` of the implicit one, which keeps stiff modes damped
    /// (amplification → −1 + 2·tol/(1 + tol) for θ = ½). Default 0.5, allowed (0, 1].
    pub level_tolerance: f64,
    /// `Some(η_k)`: factorise once at the level `η_k ≥ max C` and never
    /// refactorise (the remainder `C(t) − η_k ≤ 0` stays explicit). Faster,
    /// and adds a splitting error `(η_k − C)·(Δt/2)·D·∂v/∂t` that grows with
    /// Δt (measured in docs/porcine-gap.md). `None` (default): the
    /// tolerance band above.
    #[serde(default)]
    pub fixed_level_pa_s: Option<f64>,
}

impl DampingParams {
    /// The largest control point (Pa·s): with PCHIP (no overshoot) also the
    /// largest value of C(t).
    pub fn c_max_pa_s(&self) -> f64 {
        self.control_points.iter().fold(0.0f64, |m, p| m.max(p.1))
    }

    /// Table 3 of the paper: C_start 100, C_min 5, C_max = C_end 400 Pa·s,
    /// t_balance 0.2 s; "increases smoothly until 0.125 s". Where C_min sits
    /// is not printed; it is placed at the end of the default rotation
    /// (0.0813 s) — an assumption, editable.
    pub fn paper_table3(regions: Vec<String>) -> Self {
        Self {
            regions,
            control_points: vec![(0.0, 100.0), (0.0813, 5.0), (0.125, 400.0), (0.2, 400.0)],
            level_tolerance: 0.5,
            fixed_level_pa_s: None,
        }
    }

    /// C(t) in Pa·s.
    pub fn c_pa_s(&self, t_s: f64) -> f64 {
        let x: Vec<f64> = self.control_points.iter().map(|p| p.0).collect();
        let y: Vec<f64> = self.control_points.iter().map(|p| p.1).collect();
        Pchip::new(&x, &y).value(t_s).max(0.0)
    }
}

/// Spatial profile of a prescribed boundary velocity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum VelocityProfile {
    /// The same velocity (m/s) everywhere on the boundary.
    Uniform { velocity_m_s: [f64; 2] },
    /// Parabola across the boundary's extent, zero at its ends, mean speed
    /// `mean_m_s` (peak 1.5× the mean), along `direction` (unit vector).
    Parabolic { mean_m_s: f64, direction: [f64; 2] },
}

/// Boundary conditions on tagged boundaries (unlisted ones are traction-free).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BoundaryCondition {
    /// v = 0 relative to the (rotating) frame.
    NoSlip { boundary: String },
    /// v = profile · ramp(t); ramp = (1 − cos(π t / ramp_s))/2 for t < ramp_s, then 1.
    Velocity {
        boundary: String,
        profile: VelocityProfile,
        ramp_s: f64,
    },
    /// Traction-free (natural) — listed for documentation only.
    TractionFree { boundary: String },
}

impl BoundaryCondition {
    /// Name of the boundary this condition applies to.
    pub fn boundary(&self) -> &str {
        match self {
            Self::NoSlip { boundary }
            | Self::Velocity { boundary, .. }
            | Self::TractionFree { boundary } => boundary,
        }
    }
}

/// A named point whose displacement and velocity are recorded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub name: String,
    pub position_m: [f64; 2],
}

/// Which region is "the lens" and the pivot of its pose (point D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LensPoseParams {
    pub region: String,
    /// Reference point (m) for decentration and tilt (the anterior vertex D).
    pub pivot_m: [f64; 2],
    /// Unit vector of the optical axis in the eye frame; decentration is
    /// measured along this axis turned by +90°.
    pub optical_axis: [f64; 2],
}

/// Time stepping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeParams {
    /// Step Δt (s), > 0. Default 1e-4.
    pub dt_s: f64,
    /// End time (s), ≥ Δt.
    pub end_s: f64,
    /// Field/probe output interval (s), ≥ Δt; default 4e-4 (paper).
    pub output_interval_s: f64,
    /// θ of the θ-scheme, in [0.5, 1]: 0.5 = Crank–Nicolson (energy
    /// conserving, the budget closes to round-off), 1 = backward Euler.
    /// Default 0.5.
    pub theta: f64,
}

impl Default for TimeParams {
    fn default() -> Self {
        Self {
            dt_s: 1e-4,
            end_s: 0.33,
            output_interval_s: 4e-4,
            theta: 0.5,
        }
    }
}

/// Everything the solver needs besides the mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FsiParams {
    /// One entry per mesh region (by name).
    pub regions: Vec<RegionParams>,
    /// Rotation of the frame (globe) about `rotation_centre_m`.
    pub rotation: RotationProfile,
    /// Rotation axis position in the plane (m); default the origin.
    pub rotation_centre_m: [f64; 2],
    pub damping: Option<DampingParams>,
    pub time: TimeParams,
    /// Initial (reference) fluid pressure (Pa); 15 mmHg = 1999.8 Pa. With
    /// linear kinematics it is a static pre-state that superposes (see module doc).
    pub iop_pa: f64,
    /// Explicit convection ρ(v·∇)v in fluid regions.
    pub convection: bool,
    /// St. Venant–Kirchhoff solids (`F = I + ∇u`) through an explicit
    /// stress remainder on the linear matrix (see [`super::nonlinear`]).
    pub geometric_nonlinearity: bool,
    /// Sparse factorisation of the step matrix (LDLᵀ by default).
    #[serde(default)]
    pub linear_solver: LinearSolverKind,
    /// Pre-stressed solid regions (none by default; term
    /// [`super::terms::pretension`]).
    #[serde(default)]
    pub prestress: Vec<RegionPrestress>,
    /// Fluid regions filled by a gel (none by default; term
    /// [`super::terms::gel`]).
    #[serde(default)]
    pub gel: Vec<RegionGel>,
    pub boundary_conditions: Vec<BoundaryCondition>,
    pub probes: Vec<Probe>,
    /// Boundaries over which the fluid force (drag, lift) is integrated.
    pub force_boundaries: Vec<String>,
    pub lens: Option<LensPoseParams>,
    /// Divergence guard: stop if the total energy exceeds this many times
    /// the work put in so far (plus a floor). Default 10, allowed > 1.
    pub energy_growth_limit: f64,
    /// Uniform gravity in the lab frame (none by default; term
    /// [`super::terms::gravity`]).
    #[serde(default)]
    pub gravity: Option<Gravity>,
}

impl Default for FsiParams {
    fn default() -> Self {
        Self {
            regions: Vec::new(),
            rotation: RotationProfile::default(),
            rotation_centre_m: [0.0, 0.0],
            damping: None,
            time: TimeParams::default(),
            iop_pa: 15.0 * 133.322,
            convection: false,
            geometric_nonlinearity: false,
            linear_solver: LinearSolverKind::default(),
            prestress: Vec::new(),
            gel: Vec::new(),
            boundary_conditions: Vec::new(),
            probes: Vec::new(),
            force_boundaries: Vec::new(),
            lens: None,
            energy_growth_limit: 10.0,
            gravity: None,
        }
    }
}

/// A parameter outside its allowed range, or a name the mesh lacks.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ParamError {
    #[error("{field} = {value}: allowed range is {allowed}")]
    OutOfRange {
        field: String,
        value: f64,
        allowed: &'static str,
    },
    #[error("{field}: region `{name}` is not in the mesh (mesh regions: {known})")]
    UnknownRegion {
        field: String,
        name: String,
        known: String,
    },
    #[error("{field}: boundary `{name}` is not in the mesh (mesh boundaries: {known})")]
    UnknownBoundary {
        field: String,
        name: String,
        known: String,
    },
    #[error("mesh region `{0}` has no material in the parameters")]
    MissingMaterial(String),
    #[error("damping control points: {0}")]
    BadControlPoints(String),
    #[error(
        "geometric_nonlinearity = true is not implemented yet (St. Venant–Kirchhoff); use false"
    )]
    NotImplemented,
    #[error("rotation profile: {0}")]
    BadRotation(String),
}

/// The index of region `name` in `mesh`, or the `field`'s error naming
/// the regions the mesh has.
pub(crate) fn require_region(mesh: &TriMesh, field: &str, name: &str) -> Result<usize, ParamError> {
    mesh.region_index(name)
        .ok_or_else(|| ParamError::UnknownRegion {
            field: field.into(),
            name: name.into(),
            known: mesh
                .regions
                .iter()
                .map(|r| r.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// `Ok` when `ok` and `value` is finite, else the field's range error.
pub(crate) fn range(
    field: impl Into<String>,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), ParamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            field: field.into(),
            value,
            allowed,
        })
    }
}

impl FsiParams {
    /// Checks every range (no mesh needed).
    pub fn validate(&self) -> Result<(), ParamError> {
        for r in &self.regions {
            let f = |s: &str| format!("regions[{}].{s}", r.region);
            match r.material {
                Material::Fluid {
                    density_kg_m3,
                    viscosity_pa_s,
                } => {
                    range(
                        f("density_kg_m3"),
                        density_kg_m3,
                        density_kg_m3 > 0.0,
                        "(0, ∞) kg/m³",
                    )?;
                    range(
                        f("viscosity_pa_s"),
                        viscosity_pa_s,
                        viscosity_pa_s > 0.0,
                        "(0, ∞) Pa·s",
                    )?;
                }
                Material::Solid {
                    young_pa,
                    poisson,
                    density_kg_m3,
                } => {
                    range(f("young_pa"), young_pa, young_pa > 0.0, "(0, ∞) Pa")?;
                    range(
                        f("poisson"),
                        poisson,
                        (0.0..0.5).contains(&poisson),
                        "[0, 0.5)",
                    )?;
                    range(
                        f("density_kg_m3"),
                        density_kg_m3,
                        density_kg_m3 > 0.0,
                        "(0, ∞) kg/m³",
                    )?;
                }
                Material::Rigid => {}
            }
        }
        let t = &self.time;
        range("time.dt_s", t.dt_s, t.dt_s > 0.0, "(0, ∞) s")?;
        range("time.end_s", t.end_s, t.end_s >= t.dt_s, "[dt_s, ∞) s")?;
        range(
            "time.output_interval_s",
            t.output_interval_s,
            t.output_interval_s >= t.dt_s,
            "[dt_s, ∞) s",
        )?;
        range(
            "time.theta",
            t.theta,
            (0.5..=1.0).contains(&t.theta),
            "[0.5, 1]",
        )?;
        range("iop_pa", self.iop_pa, self.iop_pa >= 0.0, "[0, ∞) Pa")?;
        range(
            "energy_growth_limit",
            self.energy_growth_limit,
            self.energy_growth_limit > 1.0,
            "(1, ∞)",
        )?;
        for (i, c) in self.rotation_centre_m.iter().enumerate() {
            range(format!("rotation_centre_m[{i}]"), *c, true, "finite")?;
        }
        match &self.rotation {
            RotationProfile::Trapezoidal {
                angle_deg,
                peak_deg_s,
                accel_deg_s2,
                decel_deg_s2,
                start_s,
            } => {
                range(
                    "rotation.angle_deg",
                    *angle_deg,
                    *angle_deg >= 0.0,
                    "[0, ∞) °",
                )?;
                range(
                    "rotation.peak_deg_s",
                    *peak_deg_s,
                    *peak_deg_s > 0.0,
                    "(0, ∞) °/s",
                )?;
                range(
                    "rotation.accel_deg_s2",
                    *accel_deg_s2,
                    *accel_deg_s2 > 0.0,
                    "(0, ∞) °/s²",
                )?;
                range(
                    "rotation.decel_deg_s2",
                    *decel_deg_s2,
                    *decel_deg_s2 > 0.0,
                    "(0, ∞) °/s²",
                )?;
                range("rotation.start_s", *start_s, *start_s >= 0.0, "[0, ∞) s")?;
            }
            RotationProfile::Sampled { t_s, omega_rad_s } => {
                if t_s.len() != omega_rad_s.len() || t_s.len() < 2 {
                    return Err(ParamError::BadRotation(
                        "need ≥ 2 samples of equal length".into(),
                    ));
                }
                if t_s.windows(2).any(|w| !(w[1] > w[0]))
                    || omega_rad_s.iter().any(|w| !w.is_finite())
                {
                    return Err(ParamError::BadRotation(
                        "times must increase strictly, values be finite".into(),
                    ));
                }
            }
            RotationProfile::Constant { omega_rad_s } => {
                range("rotation.omega_rad_s", *omega_rad_s, true, "finite")?;
            }
            RotationProfile::None => {}
        }
        if let Some(d) = &self.damping {
            range(
                "damping.level_tolerance",
                d.level_tolerance,
                d.level_tolerance > 0.0 && d.level_tolerance <= 1.0,
                "(0, 1]",
            )?;
            if let Some(level) = d.fixed_level_pa_s {
                range(
                    "damping.fixed_level_pa_s",
                    level,
                    level.is_finite() && level >= d.c_max_pa_s(),
                    "finite and ≥ the largest damping control point",
                )?;
            }
            if d.control_points.is_empty() {
                return Err(ParamError::BadControlPoints(
                    "at least one point needed".into(),
                ));
            }
            if d.control_points.windows(2).any(|w| !(w[1].0 > w[0].0)) {
                return Err(ParamError::BadControlPoints(
                    "times must increase strictly".into(),
                ));
            }
            if let Some(p) = d
                .control_points
                .iter()
                .find(|p| !(p.1 >= 0.0) || !p.0.is_finite())
            {
                return Err(ParamError::BadControlPoints(format!(
                    "C = {} Pa·s at t = {} s: allowed [0, ∞)",
                    p.1, p.0
                )));
            }
        }
        for bc in &self.boundary_conditions {
            if let BoundaryCondition::Velocity { ramp_s, .. } = bc {
                range(
                    format!("boundary_conditions[{}].ramp_s", bc.boundary()),
                    *ramp_s,
                    *ramp_s >= 0.0,
                    "[0, ∞) s",
                )?;
            }
        }
        super::terms::validate_terms(self, None)
    }

    /// [`validate`](Self::validate) plus name checks against `mesh`.
    pub fn validate_for_mesh(&self, mesh: &TriMesh) -> Result<(), ParamError> {
        self.validate()?;
        let known_b = mesh
            .boundaries
            .iter()
            .map(|b| b.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        for r in &mesh.regions {
            if !self.regions.iter().any(|p| p.region == r.name) {
                return Err(ParamError::MissingMaterial(r.name.clone()));
            }
        }
        let region = |field: &str, name: &str| require_region(mesh, field, name).map(|_| ());
        for p in &self.regions {
            region("regions", &p.region)?;
        }
        if let Some(d) = &self.damping {
            for r in &d.regions {
                region("damping.regions", r)?;
            }
        }
        if let Some(l) = &self.lens {
            region("lens.region", &l.region)?;
        }
        super::terms::validate_terms(self, Some(mesh))?;
        let boundary = |field: &str, name: &str| {
            if mesh.boundary_index(name).is_none() {
                Err(ParamError::UnknownBoundary {
                    field: field.into(),
                    name: name.into(),
                    known: known_b.clone(),
                })
            } else {
                Ok(())
            }
        };
        for bc in &self.boundary_conditions {
            boundary("boundary_conditions", bc.boundary())?;
        }
        for b in &self.force_boundaries {
            boundary("force_boundaries", b)?;
        }
        Ok(())
    }

    /// Material of region `name`.
    pub fn material(&self, name: &str) -> Option<&Material> {
        self.regions
            .iter()
            .find(|r| r.region == name)
            .map(|r| &r.material)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_repeats_the_allowed_range() {
        let mut p = FsiParams::default();
        p.regions.push(RegionParams {
            region: "lens".into(),
            material: Material::Solid {
                young_pa: 1.5e6,
                poisson: 0.5,
                density_kg_m3: 1100.0,
            },
        });
        let e = p.validate().unwrap_err();
        assert!(e.to_string().contains("[0, 0.5)"), "{e}");
        p.regions[0].material = Material::Solid {
            young_pa: 1.5e6,
            poisson: 0.49,
            density_kg_m3: 1100.0,
        };
        assert!(p.validate().is_ok());
        p.time.theta = 0.3;
        assert!(p.validate().unwrap_err().to_string().contains("[0.5, 1]"));
    }

    #[test]
    fn table3_damping_hits_its_control_points() {
        let d = DampingParams::paper_table3(vec!["zonules".into()]);
        assert!((d.c_pa_s(0.0) - 100.0).abs() < 1e-12);
        assert!((d.c_pa_s(0.125) - 400.0).abs() < 1e-12);
        assert!((d.c_pa_s(0.3) - 400.0).abs() < 1e-12);
        assert!(d.c_pa_s(0.1) > 5.0 && d.c_pa_s(0.1) < 400.0);
    }
}
