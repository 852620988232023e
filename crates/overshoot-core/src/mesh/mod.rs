//! Tagged triangular meshes: the plain-data value every solver and viewer uses.
//!
//! A [`TriMesh`] holds node positions (metres, eye frame), counter-clockwise
//! triangles, one region tag per triangle and tagged boundary edges. Regions
//! and boundaries are named in tables so imported Gmsh meshes and the
//! built-in eye share one representation.

mod types;

pub use types::{BoundaryEdge, BoundaryInfo, RegionInfo, RegionKind, TriMesh};
