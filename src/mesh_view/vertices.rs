//! Turning a mesh into vertex bytes for [`super::gpu`]: one flat-coloured
//! triangle per element (so colours do not bleed across region borders) and
//! one line per unique edge. Node positions go from metres to millimetres.

use super::colors;
use super::gpu::GpuGeometry;
use crate::command::ColorMode;
use crate::mesh_source::MeshProduct;
use std::collections::HashSet;

/// Vertex data of `product` coloured by `mode`, tagged with `key`.
pub fn build_geometry(product: &MeshProduct, mode: ColorMode, key: u64) -> GpuGeometry {
    let mesh = &product.mesh;
    let region_colors: Vec<_> = mesh
        .regions
        .iter()
        .enumerate()
        .map(|(i, r)| colors::region_color(&r.name, i))
        .collect();
    let mm = |n: usize| {
        let p = mesh.nodes[n];
        [(p.x * 1e3) as f32, (p.y * 1e3) as f32]
    };
    let mut fill = Vec::with_capacity(mesh.triangles.len() * 3 * super::gpu::VERTEX_BYTES);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let color = match mode {
            ColorMode::Region => mesh
                .triangle_region
                .get(t)
                .and_then(|&r| region_colors.get(r).copied())
                .unwrap_or(egui::Color32::GRAY),
            ColorMode::Quality => {
                colors::quality_color(product.quality.get(t).copied().unwrap_or(0.0))
            }
        };
        for &n in tri {
            GpuGeometry::push_vertex(&mut fill, mm(n), color);
        }
    }
    let mut seen = HashSet::with_capacity(mesh.triangles.len() * 2);
    let mut edges = Vec::with_capacity(mesh.triangles.len() * 2 * 2 * super::gpu::VERTEX_BYTES);
    let edge_color = colors::edge_color();
    for tri in &mesh.triangles {
        for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
            if seen.insert((a.min(b), a.max(b))) {
                GpuGeometry::push_vertex(&mut edges, mm(a), edge_color);
                GpuGeometry::push_vertex(&mut edges, mm(b), edge_color);
            }
        }
    }
    GpuGeometry { key, fill, edges }
}

/// Bounding box of the mesh nodes in millimetres, `None` for an empty mesh.
pub fn bounds_mm(product: &MeshProduct) -> Option<([f64; 2], [f64; 2])> {
    let mut nodes = product.mesh.nodes.iter();
    let first = nodes.next()?;
    let mut min = [first.x, first.y];
    let mut max = min;
    for p in nodes {
        min = [min[0].min(p.x), min[1].min(p.y)];
        max = [max[0].max(p.x), max[1].max(p.y)];
    }
    Some(([min[0] * 1e3, min[1] * 1e3], [max[0] * 1e3, max[1] * 1e3]))
}
