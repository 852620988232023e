//! Scene files: every parameter a user can edit, in a versioned TOML format.
//!
//! A scene (`format = 1`) holds the geometry of the eye, the materials, the
//! zonules, the humors, the IOP, the rotation profile, the damping function
//! C(t), the optics (indices, illuminator, camera), the mesh settings and the
//! rendered-frame settings (`[render]`, optional: defaults when absent) and
//! the effects beyond the study's model (`[effects]`, optional: neutral
//! when absent).
//! Dimensioned values are strings with their unit (`"950 kPa"`, see
//! [`quantity`]); dimensionless ones are plain numbers.
//!
//! Loading validates everything and reports **all** problems, each with the
//! file, the line, the dotted field and the allowed range: unknown keys,
//! missing keys, wrong units, values out of their physical range, and
//! geometry that cannot be built. [`Scene::to_toml`] writes a scene back so that
//! load → save → load gives an identical [`Scene`].

mod effects;
mod error;
mod geometry;
pub mod keys;
mod materials;
mod mesh_settings;
mod motion;
mod optics;
pub mod quantity;
mod render;
mod validate;

pub use effects::EffectsParams;
pub use error::{Location, SceneError};
pub use geometry::GeometryParams;
pub use materials::{FluidMaterial, Fluids, Materials, PressureParams, SolidMaterial, Zonules};
pub use mesh_settings::{MeshParams, MeshPreset};
pub use motion::{
    DampingLaw, DampingParams, DampingPoint, LinearSolverKind, RotationParams, SimulationParams,
};
pub use optics::{CameraParams, Illuminator, OpticsParams};
pub use render::RenderParams;
pub use validate::{FieldRange, Validator, find_line};

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The scene format this version reads and writes.
pub const FORMAT_VERSION: i64 = 1;

/// The study's porcine eye, shipped as `scenes/porcine_ex_vivo_2024.toml`.
pub const PORCINE_EX_VIVO_2024_TOML: &str =
    include_str!("../../../../scenes/porcine_ex_vivo_2024.toml");

/// Everything a user can edit. SI values come from each [`quantity::Quantity::si`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub format: i64,
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub geometry: GeometryParams,
    pub materials: Materials,
    pub zonules: Zonules,
    pub fluids: Fluids,
    pub pressure: PressureParams,
    pub rotation: RotationParams,
    pub simulation: SimulationParams,
    pub damping: DampingParams,
    pub optics: OpticsParams,
    pub camera: CameraParams,
    pub mesh: MeshParams,
    /// Rendered camera frames; absent in a file means the defaults.
    #[serde(default)]
    pub render: RenderParams,
    /// Effects beyond the study's model (`[effects]`); absent = all neutral.
    #[serde(default, skip_serializing_if = "EffectsParams::is_default")]
    pub effects: EffectsParams,
}

impl Scene {
    /// The built-in default: the 2024 ex vivo porcine study.
    pub fn porcine_default() -> Scene {
        Scene::from_toml_str(
            PORCINE_EX_VIVO_2024_TOML,
            Path::new("scenes/porcine_ex_vivo_2024.toml"),
        )
        .expect("the bundled default scene is valid (checked by tests)")
    }

    /// Read and validate a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Scene::from_toml_str(&text, path)
    }

    /// Parse and validate scene text; `file` is only used in messages.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Scene, SceneError> {
        let file_buf = file.to_path_buf();
        // The format key is checked first so a newer file gets a clear message
        // instead of a list of unknown keys.
        #[derive(Deserialize)]
        struct FormatOnly {
            format: Option<i64>,
        }
        let probe: Result<FormatOnly, _> = toml::from_str(text);
        match probe {
            Ok(FormatOnly {
                format: Some(found),
            }) if found != FORMAT_VERSION => {
                return Err(SceneError::Format {
                    file: file_buf,
                    found,
                    supported: FORMAT_VERSION,
                });
            }
            Ok(FormatOnly { format: None }) => {
                return Err(SceneError::Parse {
                    file: file_buf,
                    line: None,
                    message: format!("missing `format = {FORMAT_VERSION}` at the top of the scene"),
                });
            }
            _ => {}
        }
        let scene: Scene = toml::from_str(text).map_err(|e| parse_error(&file_buf, text, &e))?;
        scene.validate_with_source(file, Some(text))?;
        Ok(scene)
    }

    /// Check every value's range and the consistency of related values.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.validate_with_source(Path::new("<scene>"), None)
    }

    /// Every numeric range the validator checks, with this scene's values
    /// (fields in the order they are checked).
    pub fn field_ranges(&self) -> Vec<FieldRange> {
        let mut v = Validator::new(Path::new("<scene>"), None);
        self.check_sections(&mut v);
        v.ranges().to_vec()
    }

    fn validate_with_source(&self, file: &Path, source: Option<&str>) -> Result<(), SceneError> {
        let mut v = Validator::new(file, source);
        self.check_sections(&mut v);
        v.finish()?;
        // Values in range may still not build an eye together (the built-in
        // geometry is skipped when the scene imports a Gmsh mesh).
        if self.mesh.import.is_none()
            && let Err(e) = crate::geometry::EyeGeometry::from_scene(self)
        {
            return Err(SceneError::Inconsistent {
                location: Validator::new(file, source).locate(&e.field),
                reason: e.reason,
            });
        }
        Ok(())
    }

    /// The range and consistency checks of every section, into `v`.
    fn check_sections(&self, v: &mut Validator) {
        self.geometry.validate(v);
        self.materials.cornea.validate(v, "materials.cornea");
        self.materials.sclera.validate(v, "materials.sclera");
        self.materials
            .ciliary_body
            .validate(v, "materials.ciliary_body");
        self.materials.lens.validate(v, "materials.lens");
        self.zonules.validate(v);
        self.fluids.aqueous.validate(v, "fluids.aqueous");
        self.fluids.vitreous.validate(v, "fluids.vitreous");
        self.pressure.validate(v);
        self.rotation.validate(v);
        self.simulation.validate(v);
        self.damping.validate(v);
        self.optics.validate(v);
        self.camera.validate(v);
        self.mesh.validate(v);
        self.render.validate(v);
        self.effects.validate(v);
    }

    /// The scene as TOML text (format 1), values in the units they were given in.
    pub fn to_toml(&self) -> String {
        toml::to_string(self)
            .expect("a scene always serialises: it holds only strings, numbers and tables")
    }

    /// Write the scene to `path`, atomically (temporary file, then rename),
    /// so a failed save never destroys the previous file.
    pub fn save(&self, path: &Path) -> Result<(), SceneError> {
        let text = format!(
            "# Overshoot scene (format {FORMAT_VERSION}). Dimensioned values carry their unit.\n{}",
            self.to_toml()
        );
        let tmp: PathBuf = path.with_extension("toml.tmp");
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, path))
            .map_err(|source| SceneError::Write {
                path: path.to_path_buf(),
                source,
            })
    }
}

fn parse_error(file: &Path, text: &str, e: &toml::de::Error) -> SceneError {
    let line = e
        .span()
        .map(|span| text[..span.start.min(text.len())].matches('\n').count() + 1);
    SceneError::Parse {
        file: file.to_path_buf(),
        line,
        message: e.message().trim().to_string(),
    }
}

#[cfg(test)]
mod tests;
