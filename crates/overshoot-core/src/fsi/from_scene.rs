//! Maps a [`Scene`] (and the eye mesh and geometry built from it) onto
//! [`FsiParams`].
//!
//! Region → material, by the mesh region's name: `*zonule*` → `[zonules]`,
//! `*lens*` → lens, `*cornea*` → cornea, `*ciliary*` → ciliary body,
//! `*sclera*` → sclera (rigid if `materials.sclera.rigid`), `*aqueous*`
//! and `*petit*`/`*canal*` → aqueous, `*vitreous*` → vitreous. The globe
//! rotates about the geometry's rotation centre; probes are A–E; the lens
//! pose pivot is D, the optical axis +y (ARCHITECTURE.md, "Frames and
//! signs"). Damping regions are matched by prefix (`zonule_anterior` covers
//! `zonule_anterior_left`, ...). Outer eye surfaces are traction-free; the
//! rigid sclera carries the no-slip condition through its region. The model
//! terms (`fsi::terms`: zonular pretension, in-plane gravity) read their
//! own scene values.

use std::path::Path;

use super::error::FsiError;
use super::params::{
    DampingParams, FsiParams, LensPoseParams, Material, ParamError, Probe, RegionParams, TimeParams,
};
use super::rotation::{CsvQuantity, RotationProfile};
use super::terms::pretension::is_zonule_region;
use super::terms::terms_from_scene;
use crate::geometry::EyeGeometry;
use crate::mesh::TriMesh;
use crate::scene::FluidMaterial;
use crate::scene::RotationParams;
use crate::scene::Scene;

fn solid(m: &crate::scene::SolidMaterial) -> Material {
    if m.rigid {
        Material::Rigid
    } else {
        Material::Solid {
            young_pa: m.youngs_modulus.si(),
            poisson: m.poisson_ratio,
            density_kg_m3: m.density.si(),
        }
    }
}

/// The humor filling a region of this (lower-cased) name, by the rule of
/// the module doc (`*vitreous*` → vitreous; `*aqueous*`, `*petit*`,
/// `*canal*` → aqueous), or `None` for a region that is not a humor.
pub fn fluid_of_region<'a>(scene: &'a Scene, lower_name: &str) -> Option<&'a FluidMaterial> {
    if lower_name.contains("vitreous") {
        Some(&scene.fluids.vitreous)
    } else if ["aqueous", "petit", "canal"]
        .iter()
        .any(|k| lower_name.contains(k))
    {
        Some(&scene.fluids.aqueous)
    } else {
        None
    }
}

/// Builds the solver parameters; `scene_dir` resolves a measured rotation CSV.
pub fn params_from_scene(
    scene: &Scene,
    mesh: &TriMesh,
    geometry: &EyeGeometry,
    scene_dir: Option<&Path>,
) -> Result<FsiParams, FsiError> {
    let mats = &scene.materials;
    let mut regions = Vec::new();
    for r in &mesh.regions {
        let n = r.name.to_lowercase();
        let material = if is_zonule_region(&n) {
            let z = &scene.zonules;
            Material::Solid {
                young_pa: z.youngs_modulus.si(),
                poisson: z.poisson_ratio,
                density_kg_m3: z.density.si(),
            }
        } else if n.contains("lens") {
            solid(&mats.lens)
        } else if n.contains("cornea") {
            solid(&mats.cornea)
        } else if n.contains("ciliary") {
            solid(&mats.ciliary_body)
        } else if n.contains("sclera") {
            solid(&mats.sclera)
        } else if let Some(fluid) = fluid_of_region(scene, &n) {
            Material::Fluid {
                density_kg_m3: fluid.density.si(),
                viscosity_pa_s: fluid.viscosity.si(),
            }
        } else {
            return Err(ParamError::MissingMaterial(r.name.clone()).into());
        };
        regions.push(RegionParams {
            region: r.name.clone(),
            material,
        });
    }
    let rotation = match trapezoid_profile(&scene.rotation) {
        Some(trapezoid) => trapezoid,
        None => measured_profile(&scene.rotation, scene_dir)?,
    };
    let sim = &scene.simulation;
    let end_s = rotation.end_s() + sim.settle_duration.si();
    let mut damped = Vec::new();
    for d in &scene.damping.regions {
        for r in &mesh.regions {
            if r.name.starts_with(d.as_str()) && !damped.contains(&r.name) {
                damped.push(r.name.clone());
            }
        }
    }
    let damping = DampingParams {
        regions: damped,
        control_points: scene
            .damping
            .points
            .iter()
            .map(|p| (p.time.si(), p.value.si()))
            .collect(),
        level_tolerance: scene.damping.level_tolerance,
        fixed_level_pa_s: scene.damping.single_factorisation.then(|| {
            scene
                .damping
                .points
                .iter()
                .fold(0.0f64, |m, p| m.max(p.value.si()))
        }),
    };
    let pr = &geometry.probes;
    let probes = [
        ("A", pr.a),
        ("B", pr.b),
        ("C", pr.c),
        ("D", pr.d),
        ("E", pr.e),
    ]
    .iter()
    .map(|(n, p)| Probe {
        name: n.to_string(),
        position_m: [p.x, p.y],
    })
    .collect();
    let lens_region = mesh
        .regions
        .iter()
        .find(|r| r.name.to_lowercase().contains("lens"))
        .map(|r| r.name.clone());
    let mut params = FsiParams {
        regions,
        rotation,
        rotation_centre_m: [geometry.rotation_center.x, geometry.rotation_center.y],
        damping: Some(damping),
        time: TimeParams {
            dt_s: sim.time_step.si(),
            end_s,
            output_interval_s: sim.output_interval.si(),
            theta: 0.5,
        },
        iop_pa: scene.pressure.iop.si(),
        convection: sim.convection,
        geometric_nonlinearity: sim.geometric_nonlinearity,
        linear_solver: sim.linear_solver,
        probes,
        lens: lens_region.map(|region| LensPoseParams {
            region,
            pivot_m: [pr.d.x, pr.d.y],
            optical_axis: [0.0, 1.0],
        }),
        ..Default::default()
    };
    // each model term reads its own scene values (zonular pretension, ...)
    terms_from_scene(scene, mesh, &mut params);
    Ok(params)
}

/// The solver's trapezoid of a scene's trapezoidal rotation (SI → degrees);
/// `None` for a measured profile, which needs its CSV file read.
pub fn trapezoid_profile(rotation: &RotationParams) -> Option<RotationProfile> {
    match rotation {
        RotationParams::Trapezoidal {
            angle,
            peak_velocity,
            acceleration,
            deceleration,
            start_time,
        } => Some(RotationProfile::Trapezoidal {
            angle_deg: angle.si().to_degrees(),
            peak_deg_s: peak_velocity.si().to_degrees(),
            accel_deg_s2: acceleration.si().to_degrees(),
            decel_deg_s2: deceleration.si().to_degrees(),
            start_s: start_time.si(),
        }),
        RotationParams::Measured { .. } => None,
    }
}

/// The profile of a scene's measured rotation, read from its CSV (relative
/// to the scene's folder), resampled by [`RotationProfile::from_csv_str`].
fn measured_profile(
    rotation: &RotationParams,
    scene_dir: Option<&Path>,
) -> Result<RotationProfile, ParamError> {
    let RotationParams::Measured { csv } = rotation else {
        return Err(ParamError::BadRotation("not a measured rotation".into()));
    };
    let path = scene_dir.map_or_else(|| Path::new(csv).to_path_buf(), |d| d.join(csv));
    let text = std::fs::read_to_string(&path)
        .map_err(|e| ParamError::BadRotation(format!("{}: {e}", path.display())))?;
    let header = text.lines().next().unwrap_or("").to_lowercase();
    let q = if header.contains("theta") {
        CsvQuantity::AngleDeg
    } else {
        CsvQuantity::OmegaDegS
    };
    RotationProfile::from_csv_str(&text, q)
        .map_err(|e| ParamError::BadRotation(format!("{}: {e}", path.display())))
}
