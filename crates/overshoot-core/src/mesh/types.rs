//! The [`TriMesh`] data type and its small geometric helpers.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

/// What a region is made of (defined with the geometry that names regions).
pub use crate::geometry::RegionKind;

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
/// Invariants (checked by [`TriMesh::validate`]): every index is in range,
/// triangles are counter-clockwise and not degenerate, no edge is shared by
/// more than two triangles, every edge on the outside of the mesh is tagged,
/// and every tagged edge is an edge of some triangle.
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

impl TriMesh {
    /// Check the invariants listed on [`TriMesh`]; the error says which one and where.
    pub fn validate(&self) -> Result<(), super::MeshError> {
        use super::MeshError::Invalid;
        use std::collections::HashMap;
        let n = self.nodes.len();
        if self.triangle_region.len() != self.triangles.len() {
            return Err(Invalid(format!(
                "{} region tags for {} triangles",
                self.triangle_region.len(),
                self.triangles.len()
            )));
        }
        if let Some(i) = self
            .nodes
            .iter()
            .position(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(Invalid(format!("node {i} has a non-finite coordinate")));
        }
        let mut edges: HashMap<(usize, usize), u32> =
            HashMap::with_capacity(self.triangles.len() * 2);
        for (t, tri) in self.triangles.iter().enumerate() {
            if tri.iter().any(|&v| v >= n) {
                return Err(Invalid(format!("triangle {t} refers to a node past {n}")));
            }
            if self.triangle_region[t] >= self.regions.len() {
                return Err(Invalid(format!("triangle {t} has an unknown region")));
            }
            let [a, b, c] = tri.map(|v| self.nodes[v]);
            let longest2 = (b - a)
                .norm_squared()
                .max((c - b).norm_squared())
                .max((a - c).norm_squared());
            let area = self.triangle_area_m2(t);
            if area.is_nan() || area <= 1e-10 * longest2 {
                return Err(Invalid(format!(
                    "triangle {t} is inverted or degenerate (area {area:e} m², nodes {tri:?})"
                )));
            }
            for k in 0..3 {
                let (u, v) = (tri[k], tri[(k + 1) % 3]);
                *edges.entry((u.min(v), u.max(v))).or_insert(0) += 1;
            }
        }
        if let Some(((u, v), _)) = edges.iter().find(|(_, c)| **c > 2) {
            return Err(Invalid(format!(
                "edge {u}–{v} is shared by more than two triangles"
            )));
        }
        let mut tagged = std::collections::HashSet::with_capacity(self.boundary_edges.len());
        for (i, e) in self.boundary_edges.iter().enumerate() {
            let [u, v] = e.nodes;
            if u >= n || v >= n || e.boundary >= self.boundaries.len() {
                return Err(Invalid(format!(
                    "boundary edge {i} has an index out of range"
                )));
            }
            if !edges.contains_key(&(u.min(v), u.max(v))) {
                return Err(Invalid(format!(
                    "boundary edge {i} ({u}–{v}) is not an edge of any triangle"
                )));
            }
            tagged.insert((u.min(v), u.max(v)));
        }
        if let Some(((u, v), _)) = edges.iter().find(|(k, c)| **c == 1 && !tagged.contains(*k)) {
            return Err(Invalid(format!(
                "outer edge {u}–{v} carries no boundary tag"
            )));
        }
        Ok(())
    }
}
