//! The [`TriMesh`] data type and its small geometric helpers.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

/// What a region is made of, as far as the solvers care.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RegionKind {
    /// Incompressible Newtonian fluid (aqueous, vitreous, channel flow).
    Fluid,
    /// Linear-elastic (optionally St. Venant–Kirchhoff) solid.
    Solid,
    /// Rigid body moving with a prescribed motion (the sclera).
    Rigid,
}

/// A named region of the mesh (one physical group of a Gmsh file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionInfo {
    /// Stable name used by scenes, e.g. `"lens"`, `"vitreous"`.
    pub name: String,
    pub kind: RegionKind,
}

/// A named boundary (a 1D physical group), e.g. `"sclera_wall"`, `"lens|aqueous"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoundaryInfo {
    pub name: String,
}

/// One tagged boundary edge between nodes `nodes[0]` and `nodes[1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoundaryEdge {
    pub nodes: [usize; 2],
    /// Index into [`TriMesh::boundaries`].
    pub boundary: usize,
}

/// A conforming triangular mesh with region and boundary tags.
///
/// Invariants (checked by [`TriMesh::validate`] once the mesh module grows it):
/// triangles are counter-clockwise with positive area, every index is in range.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TriMesh {
    /// Node positions in metres.
    pub nodes: Vec<Point2<f64>>,
    /// Counter-clockwise node triples.
    pub triangles: Vec<[usize; 3]>,
    /// Region index (into `regions`) of each triangle.
    pub triangle_region: Vec<usize>,
    pub regions: Vec<RegionInfo>,
    pub boundary_edges: Vec<BoundaryEdge>,
    pub boundaries: Vec<BoundaryInfo>,
}

impl TriMesh {
    /// Signed area (m²) of triangle `t`; positive when counter-clockwise.
    pub fn triangle_area_m2(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangles[t];
        let (pa, pb, pc) = (self.nodes[a], self.nodes[b], self.nodes[c]);
        0.5 * ((pb - pa).perp(&(pc - pa)))
    }

    /// Index of the region called `name`, if any.
    pub fn region_index(&self, name: &str) -> Option<usize> {
        self.regions.iter().position(|r| r.name == name)
    }

    /// Index of the boundary called `name`, if any.
    pub fn boundary_index(&self, name: &str) -> Option<usize> {
        self.boundaries.iter().position(|b| b.name == name)
    }
}
