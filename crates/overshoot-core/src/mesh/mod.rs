//! Tagged triangular meshes: the plain-data value every solver and viewer uses.
//!
//! A [`TriMesh`] holds node positions (metres, eye frame), counter-clockwise
//! triangles, one region tag per triangle and tagged boundary edges. Regions
//! and boundaries are named in tables so imported Gmsh meshes and the
//! built-in eye share one representation.
//!
//! * [`generate_eye_mesh`]: the built-in eye (presets `coarse`, `paper`), see `eye.rs`;
//! * [`stats()`] and [`quality::element_quality`]: COMSOL's quality measure;
//! * [`TriMesh::validate`]: the invariants every mesh keeps.

mod error;
pub mod eye;
pub mod gmsh;
pub mod quality;
pub mod refine;
pub mod size_field;
mod stats;
mod types;
pub mod vtu;

pub use error::MeshError;
pub use eye::{eye_domain, generate_eye_mesh};
pub use stats::{MeshStats, RegionStats, stats};
pub use types::{BoundaryEdge, BoundaryInfo, RegionInfo, RegionKind, TriMesh};

#[cfg(test)]
mod tests;
