//! Tagged triangular meshes: the plain-data value every solver and viewer uses.
//!
//! A [`TriMesh`] holds node positions (metres, eye frame), counter-clockwise
//! triangles, one region tag per triangle and tagged boundary edges. Regions
//! and boundaries are named in tables so imported Gmsh meshes and the
//! built-in eye share one representation.
//!
//! * [`generate_eye_mesh`]: the built-in eye (presets `coarse`, `paper`), see
//!   [`eye`] for sizes and tags, [`refine`] for the algorithm, [`size_field`];
//! * [`stats()`] and [`quality::element_quality`]: COMSOL's quality measure
//!   (1 − equiangular skew);
//! * [`gmsh`]: MSH 4.1 ASCII import/export (physical groups ↔ regions and
//!   boundaries); [`vtu`]: ParaView export with region and quality cell data;
//! * [`TriMesh::validate`]: the invariants every mesh keeps.
//!
//! Region areas: the mesh's boundary nodes lie on the polylines of
//! [`crate::geometry::PolygonalDomain`] (boundary segments are never split),
//! so per-region sums of triangle areas equal the polygon areas to rounding;
//! those differ from the exact conic/arc areas by O(h²).

mod error;
pub mod eye;
pub mod gmsh;
pub mod quality;
pub mod refine;
mod scene_mesh;
pub mod size_field;
mod stats;
mod types;
pub mod vtu;

pub use error::MeshError;
pub use eye::{eye_domain, generate_eye_mesh};
pub use scene_mesh::mesh_for_scene;
pub use stats::{MeshStats, RegionStats, stats};
pub use types::{BoundaryEdge, BoundaryInfo, RegionInfo, RegionKind, TriMesh};

#[cfg(test)]
mod tests;
