//! Degree-of-freedom maps for continuous P2 and group-wise P1 spaces.

use std::collections::HashMap;

use crate::mesh::TriMesh;

use super::element::ElementGeometry;

/// Continuous P2 space: dofs `0..n_vertices` are the mesh vertices,
/// `n_vertices..` the edge midpoints (one per unique edge).
#[derive(Clone, Debug)]
pub struct P2Space {
    /// Number of mesh vertices.
    pub n_vertices: usize,
    /// Unique edges as sorted vertex pairs; edge `e` owns dof `n_vertices + e`.
    pub edges: Vec<[usize; 2]>,
    /// The six dofs of each triangle, in P2 node order.
    pub elem_dofs: Vec<[usize; 6]>,
    /// Position of every dof (midpoints may be moved onto curved boundaries).
    pub dof_coords: Vec<[f64; 2]>,
    /// Midpoint dof of each mesh boundary edge (same order as
    /// [`TriMesh::boundary_edges`]); `None` if the edge is not a mesh edge.
    pub boundary_edge_mid: Vec<Option<usize>>,
    edge_index: HashMap<(usize, usize), usize>,
}

impl P2Space {
    /// Builds the P2 dof map of `mesh` with straight edges.
    pub fn new(mesh: &TriMesh) -> Self {
        let n_vertices = mesh.nodes.len();
        let mut edge_index = HashMap::new();
        let mut edges = Vec::new();
        let mut elem_dofs = Vec::with_capacity(mesh.triangles.len());
        for tri in &mesh.triangles {
            let mut dofs = [tri[0], tri[1], tri[2], 0, 0, 0];
            for (k, (a, b)) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])]
                .into_iter()
                .enumerate()
            {
                let key = (a.min(b), a.max(b));
                let e = *edge_index.entry(key).or_insert_with(|| {
                    edges.push([key.0, key.1]);
                    edges.len() - 1
                });
                dofs[3 + k] = n_vertices + e;
            }
            elem_dofs.push(dofs);
        }
        let mut dof_coords: Vec<[f64; 2]> = mesh.nodes.iter().map(|p| [p.x, p.y]).collect();
        for e in &edges {
            let (a, b) = (mesh.nodes[e[0]], mesh.nodes[e[1]]);
            dof_coords.push([0.5 * (a.x + b.x), 0.5 * (a.y + b.y)]);
        }
        let boundary_edge_mid = mesh
            .boundary_edges
            .iter()
            .map(|be| {
                let [a, b] = be.nodes;
                edge_index
                    .get(&(a.min(b), a.max(b)))
                    .map(|e| n_vertices + e)
            })
            .collect();
        Self {
            n_vertices,
            edges,
            elem_dofs,
            dof_coords,
            boundary_edge_mid,
            edge_index,
        }
    }

    /// Number of scalar dofs.
    pub fn n_dofs(&self) -> usize {
        self.dof_coords.len()
    }

    /// Midpoint dof of the edge between vertices `a` and `b`, if it exists.
    pub fn edge_dof(&self, a: usize, b: usize) -> Option<usize> {
        self.edge_index
            .get(&(a.min(b), a.max(b)))
            .map(|e| self.n_vertices + e)
    }

    /// Moves the midpoints of the boundary edges tagged `boundary` onto the
    /// circle `(centre, radius)` (second-order geometry for curved walls).
    pub fn snap_boundary_to_circle(
        &mut self,
        mesh: &TriMesh,
        boundary: usize,
        centre: [f64; 2],
        radius: f64,
    ) {
        for (be, mid) in mesh.boundary_edges.iter().zip(&self.boundary_edge_mid) {
            if be.boundary != boundary {
                continue;
            }
            if let Some(m) = *mid {
                let p = self.dof_coords[m];
                let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                let r = (dx * dx + dy * dy).sqrt();
                if r > 0.0 {
                    self.dof_coords[m] = [centre[0] + dx * radius / r, centre[1] + dy * radius / r];
                }
            }
        }
    }

    /// Geometry of triangle `t` (uses the possibly curved midpoints).
    pub fn geometry(&self, t: usize) -> ElementGeometry {
        let d = self.elem_dofs[t];
        ElementGeometry {
            nodes: d.map(|i| self.dof_coords[i]),
        }
    }

    /// All dofs (vertices and midpoints) on boundary `boundary`.
    pub fn boundary_dofs(&self, mesh: &TriMesh, boundary: usize) -> Vec<usize> {
        let mut out = Vec::new();
        for (be, mid) in mesh.boundary_edges.iter().zip(&self.boundary_edge_mid) {
            if be.boundary == boundary {
                out.extend_from_slice(&be.nodes);
                if let Some(m) = mid {
                    out.push(*m);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// P1 space that is continuous inside each *group* of triangles and
/// discontinuous between groups; triangles with group `None` carry no dofs.
#[derive(Clone, Debug)]
pub struct P1GroupSpace {
    /// The three dofs of each triangle (or `None`).
    pub elem_dofs: Vec<Option<[usize; 3]>>,
    /// `(vertex, group)` of every dof.
    pub dof_owner: Vec<(usize, usize)>,
}

impl P1GroupSpace {
    /// Builds the map; `group_of_triangle[t]` is the group of triangle `t`.
    pub fn new(mesh: &TriMesh, group_of_triangle: &[Option<usize>]) -> Self {
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut dof_owner = Vec::new();
        let elem_dofs = mesh
            .triangles
            .iter()
            .zip(group_of_triangle)
            .map(|(tri, g)| {
                g.map(|g| {
                    tri.map(|v| {
                        *index.entry((v, g)).or_insert_with(|| {
                            dof_owner.push((v, g));
                            dof_owner.len() - 1
                        })
                    })
                })
            })
            .collect();
        Self {
            elem_dofs,
            dof_owner,
        }
    }

    /// Number of dofs.
    pub fn n_dofs(&self) -> usize {
        self.dof_owner.len()
    }
}
