//! From a parsed [`CaseFile`] to a ready problem: the mesh (built-in
//! mesher or Gmsh import), its P2 space (with curved boundaries), and the
//! solver's [`FsiParams`]. Every mesh region needs a material and every
//! mesh boundary a condition; names the mesh lacks are refused with the
//! list of the mesh's own; each error carries the file and line of the key.

use std::path::{Path, PathBuf};

use super::error::CaseError;
use super::format::{
    BoundarySpec, CaseFile, CsvColumnSpec, MeshSpec, PhysicsSpec, PointSpec, ProfileSpec,
    RegionSpec, RotationSpec, TimeSpec,
};
use crate::fem::P2Space;
use crate::fem::test_meshes;
use crate::fsi::params::{
    BoundaryCondition, DampingParams, FsiParams, Gravity, LensPoseParams, Material, ParamError,
    Probe, RegionGel, RegionParams, RegionPrestress, TimeParams, VelocityProfile,
};
use crate::fsi::rotation::{CsvQuantity, RotationProfile};
use crate::fsi::steady_fsi::SteadyFsiControls;
use crate::mesh::{RegionKind, TriMesh};
use crate::scene::find_line;
use crate::scene::quantity::{Dimension, Quantity};
use crate::verification::{channel_mesh, eye_checks};

/// How the problem is solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolveMode {
    /// θ-scheme time stepping with `params.time`.
    Transient,
    /// Steady Newton (fluid-only meshes; ramps ignored).
    Steady {
        max_iterations: usize,
        tolerance: f64,
    },
    /// Steady FSI by mesh-update fixed point (fluid + solids, no rotation).
    SteadyFsi(SteadyFsiControls),
}

/// A named set of boundaries whose forces are summed.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceGroup {
    pub name: String,
    pub boundaries: Vec<String>,
}

/// A published value to compare a result key against.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub quantity: String,
    pub value: f64,
    pub tolerance: f64,
    pub source: String,
}

/// A case ready to run.
#[derive(Clone, Debug)]
pub struct Case {
    pub file: PathBuf,
    pub name: String,
    pub description: String,
    pub mesh: TriMesh,
    pub space: P2Space,
    pub params: FsiParams,
    pub mode: SolveMode,
    pub force_groups: Vec<ForceGroup>,
    pub references: Vec<Reference>,
}

/// Line lookup and error construction for one source text.
pub(super) struct Ctx<'a> {
    pub file: &'a Path,
    pub source: &'a str,
}

impl Ctx<'_> {
    /// Line of the dotted key, or of its table when the key is absent.
    pub fn line(&self, field: &str) -> Option<usize> {
        find_line(self.source, field)
    }

    /// Line of the table header `[table]`.
    pub fn table_line(&self, table: &str) -> Option<usize> {
        find_line(self.source, &format!("{table}.\u{1}"))
    }

    pub fn invalid(&self, field: &str, message: impl Into<String>) -> CaseError {
        CaseError::Invalid {
            file: self.file.to_path_buf(),
            line: self.line(field),
            field: field.to_string(),
            message: message.into(),
        }
    }
}

fn point(p: &PointSpec) -> [f64; 2] {
    [p[0].si(), p[1].si()]
}

/// A value in degrees (or degrees per second, ...): the number as written
/// when the unit is already degrees, so `"90 deg"` gives exactly 90.
fn degrees<D: Dimension>(q: &Quantity<D>) -> f64 {
    if q.unit().starts_with("deg") || q.unit().starts_with('°') {
        q.value()
    } else {
        q.si().to_degrees()
    }
}

fn names<'a>(it: impl Iterator<Item = &'a str>) -> String {
    it.collect::<Vec<_>>().join(", ")
}

fn build_mesh(ctx: &Ctx, spec: &MeshSpec) -> Result<TriMesh, CaseError> {
    let bad = |field: &str, m: String| ctx.invalid(&format!("mesh.{field}"), m);
    match spec {
        MeshSpec::TurekHronChannel {
            body_spacing,
            wall_spacing,
            max_cell_area,
            with_bar,
            ..
        } => {
            for (f, v) in [
                ("body_spacing", body_spacing.si()),
                ("wall_spacing", wall_spacing.si()),
                ("max_cell_area", max_cell_area.si()),
            ] {
                if !(v > 0.0) {
                    return Err(bad(f, format!("{v} (SI): allowed (0, ∞)")));
                }
            }
            if body_spacing.si() < 2e-4 || max_cell_area.si() < 1e-7 {
                return Err(bad(
                    "body_spacing",
                    "finer than 0.2 mm / 1e-7 m^2 would need millions of cells".into(),
                ));
            }
            let res = channel_mesh::ChannelResolution {
                h_body_m: body_spacing.si(),
                h_wall_m: wall_spacing.si(),
                max_area_m2: max_cell_area.si(),
            };
            channel_mesh::channel_mesh(res, *with_bar).map_err(|e| bad("source", e))
        }
        MeshSpec::Disc {
            radius,
            rings,
            grading,
            ..
        } => {
            if !(radius.si() > 0.0) || !(1..=400).contains(rings) || !(0.0..0.9).contains(grading) {
                return Err(bad(
                    "rings",
                    format!(
                        "radius {radius} (> 0), rings {rings} (1 … 400), grading {grading} ([0, 0.9)) out of range"
                    ),
                ));
            }
            Ok(test_meshes::disc(
                radius.si(),
                *rings,
                *grading,
                RegionKind::Fluid,
            ))
        }
        MeshSpec::Rectangle {
            width,
            height,
            cells_x,
            cells_y,
            ..
        } => {
            let ok = width.si() > 0.0
                && height.si() > 0.0
                && (1..=2000).contains(cells_x)
                && (1..=2000).contains(cells_y);
            if !ok {
                return Err(bad(
                    "cells_x",
                    "width, height > 0 and 1 … 2000 cells per side".into(),
                ));
            }
            Ok(test_meshes::rectangle(
                *cells_x,
                *cells_y,
                width.si(),
                height.si(),
                vec![test_meshes::region("domain", RegionKind::Fluid)],
                |_| 0,
            ))
        }
        MeshSpec::TurekHronFlag { cells_x, cells_y } => {
            let ok = (1..=2000).contains(cells_x) && (1..=200).contains(cells_y);
            if !ok {
                return Err(bad(
                    "cells_x",
                    "1 … 2000 cells along the flag, 1 … 200 across".into(),
                ));
            }
            Ok(crate::verification::turek_hron_csm::csm_flag_mesh(
                *cells_x, *cells_y,
            ))
        }
        MeshSpec::ToyEye { rings, .. } => {
            if !(4..=200).contains(rings) {
                return Err(bad("rings", format!("{rings}: allowed 4 … 200")));
            }
            Ok(eye_checks::toy_eye_mesh(*rings))
        }
        MeshSpec::Gmsh { file, .. } => {
            let path = ctx.file.parent().unwrap_or(Path::new(".")).join(file);
            crate::mesh::gmsh::read_msh_file(&path).map_err(|e| bad("file", e.to_string()))
        }
    }
}

fn material(ctx: &Ctx, name: &str, spec: &RegionSpec) -> Result<Material, CaseError> {
    Ok(match spec {
        RegionSpec::Fluid {
            density, viscosity, ..
        } => Material::Fluid {
            density_kg_m3: density.si(),
            viscosity_pa_s: viscosity.si(),
        },
        RegionSpec::Solid {
            young_modulus,
            poisson_ratio,
            density,
            ..
        } => {
            if !(0.0..0.5).contains(poisson_ratio) {
                return Err(ctx.invalid(
                    &format!("regions.{name}.poisson_ratio"),
                    format!("{poisson_ratio}: allowed [0, 0.5)"),
                ));
            }
            Material::Solid {
                young_pa: young_modulus.si(),
                poisson: *poisson_ratio,
                density_kg_m3: density.si(),
            }
        }
        RegionSpec::Rigid => Material::Rigid,
    })
}

/// The positive values of one pressure field of the regions
/// (`regions.NAME.FIELD`, picked from a region's spec by `pick`; 0 is the
/// same as absent). A value that is negative or not finite is refused as
/// `what` ("a tension") at the field.
fn positive_region_pressures(
    ctx: &Ctx,
    file: &CaseFile,
    field: &str,
    what: &str,
    pick: impl Fn(&RegionSpec) -> Option<f64>,
) -> Result<Vec<(String, f64)>, CaseError> {
    let mut out = Vec::new();
    for (name, spec) in &file.regions {
        let Some(pa) = pick(spec) else {
            continue;
        };
        if !(pa >= 0.0 && pa.is_finite()) {
            return Err(ctx.invalid(
                &format!("regions.{name}.{field}"),
                format!("{pa} Pa: {what} must be finite and ≥ 0"),
            ));
        }
        if pa > 0.0 {
            out.push((name.clone(), pa));
        }
    }
    Ok(out)
}

/// The gel fluid regions (`shear_modulus` of a fluid region, ≥ 0 Pa).
fn gel(ctx: &Ctx, file: &CaseFile) -> Result<Vec<RegionGel>, CaseError> {
    let pick = |spec: &RegionSpec| match spec {
        RegionSpec::Fluid {
            shear_modulus: Some(g),
            ..
        } => Some(g.si()),
        _ => None,
    };
    Ok(
        positive_region_pressures(ctx, file, "shear_modulus", "a shear modulus", pick)?
            .into_iter()
            .map(|(region, shear_modulus_pa)| RegionGel {
                region,
                shear_modulus_pa,
            })
            .collect(),
    )
}

/// The regions' `pretension` values (solid regions only, ≥ 0 Pa).
fn prestress(ctx: &Ctx, file: &CaseFile) -> Result<Vec<RegionPrestress>, CaseError> {
    let pick = |spec: &RegionSpec| match spec {
        RegionSpec::Solid {
            pretension: Some(s),
            ..
        } => Some(s.si()),
        _ => None,
    };
    Ok(
        positive_region_pressures(ctx, file, "pretension", "a tension", pick)?
            .into_iter()
            .map(|(region, stress_pa)| RegionPrestress { region, stress_pa })
            .collect(),
    )
}

fn unit_direction(ctx: &Ctx, field: &str, d: [f64; 2]) -> Result<[f64; 2], CaseError> {
    let n = d[0].hypot(d[1]);
    if !((n - 1.0).abs() < 1e-9) {
        return Err(ctx.invalid(field, format!("{d:?} is not a unit vector (length {n})")));
    }
    Ok(d)
}

fn condition(
    ctx: &Ctx,
    name: &str,
    spec: &BoundarySpec,
) -> Result<Option<BoundaryCondition>, CaseError> {
    let boundary = name.to_string();
    let field = |k: &str| format!("boundaries.{name}.{k}");
    let ramp = |r: &Option<Quantity<Time>>| -> Result<f64, CaseError> {
        let v = r.map_or(0.0, |q| q.si());
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(ctx.invalid(&field("ramp"), format!("{v} s: allowed [0, ∞) s")))
        }
    };
    Ok(match spec {
        BoundarySpec::NoSlip => Some(BoundaryCondition::NoSlip { boundary }),
        BoundarySpec::TractionFree => Some(BoundaryCondition::TractionFree { boundary }),
        BoundarySpec::Interface => None,
        BoundarySpec::MovingWall { velocity, ramp: r } => Some(BoundaryCondition::Velocity {
            boundary,
            profile: VelocityProfile::Uniform {
                velocity_m_s: [velocity[0].si(), velocity[1].si()],
            },
            ramp_s: ramp(r)?,
        }),
        BoundarySpec::Velocity {
            profile,
            mean,
            peak,
            direction,
            ramp: r,
        } => {
            let direction = unit_direction(ctx, &field("direction"), *direction)?;
            let mean_m_s = match (mean, peak, profile) {
                (Some(m), None, _) => m.si(),
                (None, Some(p), ProfileSpec::Parabolic) => p.si() / 1.5,
                (None, Some(p), ProfileSpec::Uniform) => p.si(),
                _ => {
                    return Err(ctx.invalid(
                        &field("mean"),
                        "give exactly one of `mean` and `peak` (parabolic: peak = 1.5 mean)",
                    ));
                }
            };
            let profile = match profile {
                ProfileSpec::Parabolic => VelocityProfile::Parabolic {
                    mean_m_s,
                    direction,
                },
                ProfileSpec::Uniform => VelocityProfile::Uniform {
                    velocity_m_s: [mean_m_s * direction[0], mean_m_s * direction[1]],
                },
            };
            Some(BoundaryCondition::Velocity {
                boundary,
                profile,
                ramp_s: ramp(r)?,
            })
        }
    })
}

use crate::scene::quantity::Time;

fn rotation(ctx: &Ctx, spec: &RotationSpec) -> Result<RotationProfile, CaseError> {
    Ok(match spec {
        RotationSpec::None => RotationProfile::None,
        RotationSpec::Constant { angular_velocity } => RotationProfile::Constant {
            omega_rad_s: angular_velocity.si(),
        },
        RotationSpec::Trapezoidal {
            angle,
            peak_velocity,
            acceleration,
            deceleration,
            start_time,
        } => RotationProfile::Trapezoidal {
            angle_deg: degrees(angle),
            peak_deg_s: degrees(peak_velocity),
            accel_deg_s2: degrees(acceleration),
            decel_deg_s2: degrees(deceleration),
            start_s: start_time.map_or(0.0, |q| q.si()),
        },
        RotationSpec::Csv { file, column } => {
            let path = ctx.file.parent().unwrap_or(Path::new(".")).join(file);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                ctx.invalid(
                    "rotation.file",
                    format!("cannot read {}: {e}", path.display()),
                )
            })?;
            let q = match column {
                CsvColumnSpec::AngleDeg => CsvQuantity::AngleDeg,
                CsvColumnSpec::AngularVelocityDegS => CsvQuantity::OmegaDegS,
            };
            RotationProfile::from_csv_str(&text, q)
                .map_err(|e| ctx.invalid("rotation.file", format!("{}: {e}", path.display())))?
        }
    })
}

/// Dotted case-file location of a [`ParamError`] field such as `time.dt_s`.
fn param_error_field(e: &ParamError) -> String {
    let raw = match e {
        ParamError::OutOfRange { field, .. }
        | ParamError::UnknownRegion { field, .. }
        | ParamError::UnknownBoundary { field, .. } => field.as_str(),
        ParamError::BadControlPoints(_) => "damping.points",
        ParamError::BadRotation(_) => "rotation.profile",
        ParamError::MissingMaterial(_) => "regions",
        ParamError::NotImplemented => "physics",
    };
    let map = [
        ("time.dt_s", "time.step"),
        ("time.end_s", "time.end"),
        ("time.output_interval_s", "time.output_interval"),
        ("time.theta", "time.theta"),
        ("iop_pa", "physics.iop"),
        ("energy_growth_limit", "physics.energy_growth_limit"),
        ("gravity.accel_m_s2[0]", "physics.gravity"),
        ("gravity.accel_m_s2[1]", "physics.gravity"),
        ("gravity.ramp_s", "physics.gravity_ramp"),
        ("damping.level_tolerance", "damping.level_tolerance"),
    ];
    if let Some((_, to)) = map.iter().find(|(from, _)| *from == raw) {
        return to.to_string();
    }
    if let Some(rest) = raw.strip_prefix("regions[")
        && let Some((name, key)) = rest.split_once("].")
    {
        let key = match key {
            "density_kg_m3" => "density",
            "viscosity_pa_s" => "viscosity",
            "young_pa" => "young_modulus",
            _ => key,
        };
        return format!("regions.{name}.{key}");
    }
    if raw.starts_with("rotation.") {
        return "rotation.profile".into();
    }
    raw.to_string()
}

/// Time parameters of steady modes: unused by the steady solvers; valid
/// values keep the parameter validation simple.
fn unused_time() -> TimeParams {
    TimeParams {
        dt_s: 1.0,
        end_s: 1.0,
        output_interval_s: 1.0,
        theta: 1.0,
    }
}

/// Builds the mesh and the parameters of `file` (parsed from `ctx.source`).
pub(super) fn build(ctx: &Ctx, file: CaseFile) -> Result<Case, CaseError> {
    let region_prestress = prestress(ctx, &file)?;
    let region_gel = gel(ctx, &file)?;
    let mut mesh = build_mesh(ctx, &file.mesh)?;
    let mesh_line = ctx.table_line("mesh");
    let mesh_regions = names(mesh.regions.iter().map(|r| r.name.as_str()));
    let mesh_boundaries = names(mesh.boundaries.iter().map(|b| b.name.as_str()));
    let missing = |what: &str, name: &str, table: &str| CaseError::Invalid {
        file: ctx.file.to_path_buf(),
        line: mesh_line,
        field: "mesh".into(),
        message: format!(
            "mesh {what} `{name}` has no [{table}.{name}] entry (every mesh {what} needs one)"
        ),
    };
    // regions, in mesh order (the solver indexes them so)
    for name in file.regions.keys() {
        if mesh.region_index(name).is_none() {
            return Err(CaseError::Invalid {
                file: ctx.file.to_path_buf(),
                line: ctx.table_line(&format!("regions.{name}")),
                field: format!("regions.{name}"),
                message: format!(
                    "region `{name}` is not in the mesh (mesh regions: {mesh_regions})"
                ),
            });
        }
    }
    let mut regions = Vec::new();
    for r in &mut mesh.regions {
        let spec = file
            .regions
            .get(&r.name)
            .ok_or_else(|| missing("region", &r.name, "regions"))?;
        let m = material(ctx, &r.name, spec)?;
        r.kind = match m {
            Material::Fluid { .. } => RegionKind::Fluid,
            Material::Solid { .. } => RegionKind::Solid,
            Material::Rigid => RegionKind::Rigid,
        };
        regions.push(RegionParams {
            region: r.name.clone(),
            material: m,
        });
    }
    // boundaries, in mesh order
    for name in file.boundaries.keys() {
        if mesh.boundary_index(name).is_none() {
            return Err(CaseError::Invalid {
                file: ctx.file.to_path_buf(),
                line: ctx.table_line(&format!("boundaries.{name}")),
                field: format!("boundaries.{name}"),
                message: format!(
                    "boundary `{name}` is not in the mesh (mesh boundaries: {mesh_boundaries})"
                ),
            });
        }
    }
    let mut boundary_conditions = Vec::new();
    for b in &mesh.boundaries {
        let spec = file
            .boundaries
            .get(&b.name)
            .ok_or_else(|| missing("boundary", &b.name, "boundaries"))?;
        boundary_conditions.extend(condition(ctx, &b.name, spec)?);
    }
    let check_region = |field: &str, name: &str| {
        if mesh.region_index(name).is_none() {
            Err(ctx.invalid(
                field,
                format!("region `{name}` is not in the mesh (mesh regions: {mesh_regions})"),
            ))
        } else {
            Ok(())
        }
    };
    let check_boundary = |field: &str, name: &str| {
        if mesh.boundary_index(name).is_none() {
            Err(ctx.invalid(
                field,
                format!(
                    "boundary `{name}` is not in the mesh (mesh boundaries: {mesh_boundaries})"
                ),
            ))
        } else {
            Ok(())
        }
    };
    // forces
    let mut force_groups = Vec::new();
    let mut force_boundaries: Vec<String> = Vec::new();
    for (i, f) in file.forces.iter().enumerate() {
        let field = format!("forces[{i}].boundaries");
        if f.boundaries.is_empty() {
            return Err(ctx.invalid(&field, "list at least one boundary"));
        }
        for b in &f.boundaries {
            check_boundary(&field, b)?;
            if !force_boundaries.contains(b) {
                force_boundaries.push(b.clone());
            }
        }
        if file.forces[..i].iter().any(|g| g.name == f.name) {
            return Err(ctx.invalid(
                &format!("forces[{i}].name"),
                format!("`{}` is used twice", f.name),
            ));
        }
        force_groups.push(ForceGroup {
            name: f.name.clone(),
            boundaries: f.boundaries.clone(),
        });
    }
    // probes must lie in the mesh
    let mut probes = Vec::new();
    for (i, p) in file.probes.iter().enumerate() {
        let position_m = point(&p.position);
        if crate::fsi::locate::locate(&mesh, position_m).is_none() {
            return Err(ctx.invalid(
                &format!("probes[{i}].position"),
                format!("probe `{}` at {position_m:?} m is outside the mesh", p.name),
            ));
        }
        if file.probes[..i].iter().any(|q| q.name == p.name) {
            return Err(ctx.invalid(
                &format!("probes[{i}].name"),
                format!("`{}` is used twice", p.name),
            ));
        }
        probes.push(Probe {
            name: p.name.clone(),
            position_m,
        });
    }
    let lens = match &file.lens {
        Some(l) => {
            check_region("lens.region", &l.region)?;
            Some(LensPoseParams {
                region: l.region.clone(),
                pivot_m: point(&l.pivot),
                optical_axis: unit_direction(ctx, "lens.optical_axis", l.optical_axis)?,
            })
        }
        None => None,
    };
    let damping = match &file.damping {
        Some(d) => {
            for r in &d.regions {
                check_region("damping.regions", r)?;
            }
            Some(DampingParams {
                regions: d.regions.clone(),
                control_points: d
                    .points
                    .iter()
                    .map(|p| (p.time.si(), p.value.si()))
                    .collect(),
                level_tolerance: d.level_tolerance,
                // case files keep the refactorising band (no fixed level yet)
                fixed_level_pa_s: None,
            })
        }
        None => None,
    };
    let (mode, time) = match &file.time {
        TimeSpec::Transient {
            step,
            end,
            output_interval,
            theta,
        } => (
            SolveMode::Transient,
            TimeParams {
                dt_s: step.si(),
                end_s: end.si(),
                output_interval_s: output_interval.si(),
                theta: *theta,
            },
        ),
        TimeSpec::Steady {
            max_iterations,
            tolerance,
        } => {
            let ok = (1..=200).contains(max_iterations) && *tolerance > 0.0 && *tolerance < 1.0;
            if !ok {
                return Err(ctx.invalid(
                    "time.max_iterations",
                    "max_iterations 1 … 200 and tolerance in (0, 1)",
                ));
            }
            if mesh.regions.iter().any(|r| r.kind != RegionKind::Fluid) {
                return Err(ctx.invalid(
                    "time.mode",
                    "steady mode solves fluid-only problems; this mesh has solid or rigid regions",
                ));
            }
            (
                SolveMode::Steady {
                    max_iterations: *max_iterations,
                    tolerance: *tolerance,
                },
                unused_time(),
            )
        }
        TimeSpec::SteadyFsi {
            max_iterations,
            tolerance,
            relaxation,
            newton_max_iterations,
            newton_tolerance,
        } => {
            let ranges = [
                ("time.max_iterations", (1..=500).contains(max_iterations)),
                ("time.tolerance", *tolerance > 0.0 && *tolerance < 1.0),
                ("time.relaxation", *relaxation > 0.0 && *relaxation <= 1.0),
                (
                    "time.newton_max_iterations",
                    (1..=200).contains(newton_max_iterations),
                ),
                (
                    "time.newton_tolerance",
                    *newton_tolerance > 0.0 && *newton_tolerance < 1.0,
                ),
            ];
            if let Some((field, _)) = ranges.iter().find(|(_, ok)| !ok) {
                return Err(ctx.invalid(
                    field,
                    "allowed: max_iterations 1 … 500, tolerance (0, 1), relaxation (0, 1], newton_max_iterations 1 … 200, newton_tolerance (0, 1)",
                ));
            }
            if !mesh.regions.iter().any(|r| r.kind == RegionKind::Solid) {
                return Err(ctx.invalid(
                    "time.mode",
                    "steady_fsi needs at least one solid region (use mode = \"steady\" for fluid-only cases)",
                ));
            }
            if !matches!(file.rotation, RotationSpec::None) {
                return Err(ctx.invalid(
                    "time.mode",
                    "steady_fsi needs a non-rotating frame ([rotation] profile = \"none\")",
                ));
            }
            (
                SolveMode::SteadyFsi(SteadyFsiControls {
                    max_iterations: *max_iterations,
                    tolerance: *tolerance,
                    initial_relaxation: *relaxation,
                    newton_max_iterations: *newton_max_iterations,
                    newton_tolerance: *newton_tolerance,
                }),
                unused_time(),
            )
        }
    };
    if !matches!(mode, SolveMode::Transient) {
        // the steady solvers have linear solids and no body force
        if file.physics.geometric_nonlinearity {
            return Err(ctx.invalid(
                "physics.geometric_nonlinearity",
                "the steady modes solve small-strain solids; use mode = \"transient\" for St. Venant–Kirchhoff",
            ));
        }
        if file.physics.gravity.is_some() {
            return Err(ctx.invalid(
                "physics.gravity",
                "the steady modes have no body force; use mode = \"transient\"",
            ));
        }
    }
    let params = FsiParams {
        regions,
        rotation: rotation(ctx, &file.rotation)?,
        rotation_centre_m: point(&file.physics.rotation_centre),
        damping,
        time,
        iop_pa: file.physics.iop.si(),
        convection: file.physics.convection,
        geometric_nonlinearity: file.physics.geometric_nonlinearity,
        linear_solver: file.physics.linear_solver,
        prestress: region_prestress,
        gel: region_gel,
        boundary_conditions,
        probes,
        force_boundaries,
        lens,
        energy_growth_limit: file.physics.energy_growth_limit,
        gravity: gravity(&file.physics),
    };
    params.validate_for_mesh(&mesh).map_err(|e| {
        let field = param_error_field(&e);
        ctx.invalid(&field, e.to_string())
    })?;
    // P2 space with curved boundaries
    let mut space = P2Space::new(&mesh);
    for (i, c) in file.mesh.curved().iter().enumerate() {
        let field = format!("mesh.curved[{i}].boundary");
        check_boundary(&field, &c.boundary)?;
        if !(c.radius.si() > 0.0) {
            return Err(ctx.invalid(&format!("mesh.curved[{i}].radius"), "allowed (0, ∞)"));
        }
        let b = mesh.boundary_index(&c.boundary).expect("checked");
        space.snap_boundary_to_circle(&mesh, b, point(&c.centre), c.radius.si());
    }
    let references = super::reference::check_keys(ctx, &file, &force_groups, &params)?;
    Ok(Case {
        file: ctx.file.to_path_buf(),
        name: file.name,
        description: file.description,
        mesh,
        space,
        params,
        mode,
        force_groups,
        references,
    })
}

/// `[physics] gravity` (and its ramp) as solver parameters.
fn gravity(physics: &PhysicsSpec) -> Option<Gravity> {
    physics.gravity.as_ref().map(|g| Gravity {
        accel_m_s2: [g[0].si(), g[1].si()],
        ramp_s: physics.gravity_ramp.si(),
    })
}
