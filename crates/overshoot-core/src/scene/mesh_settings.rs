//! `[mesh]`: which mesh the scene uses and how fine it is.

use super::quantity::{Length, Quantity};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

/// Named mesh resolutions of the built-in eye.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshPreset {
    /// A few thousand elements, for live preview.
    Coarse,
    /// About 48,000 elements, like the study.
    Paper,
}

impl std::str::FromStr for MeshPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "coarse" => Ok(Self::Coarse),
            "paper" => Ok(Self::Paper),
            other => Err(format!(
                "unknown mesh preset '{other}': use coarse or paper"
            )),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshParams {
    pub preset: MeshPreset,
    /// Multiplies every target element size of the preset (1 = as designed).
    pub size_scale: f64,
    /// Minimum number of elements across each zonule band.
    pub elements_across_zonule: u32,
    /// Use this Gmsh MSH 4.1 file (relative to the scene) instead of the built-in eye.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub import: Option<String>,
    /// Largest element edge anywhere (caps the size field far from interfaces).
    pub max_element_size: Quantity<Length>,
}

impl MeshParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.number("mesh.size_scale", self.size_scale, 0.05, 20.0);
        v.number(
            "mesh.elements_across_zonule",
            self.elements_across_zonule as f64,
            1.0,
            10.0,
        );
        v.quantity(
            "mesh.max_element_size",
            &self.max_element_size,
            0.01,
            10.0,
            "mm",
        );
    }
}
