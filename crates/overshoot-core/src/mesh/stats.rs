//! Summary figures of a mesh: counts, quality, and elements and area per region.

use super::{TriMesh, quality::element_quality};
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionStats {
    pub elements: usize,
    pub area_m2: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshStats {
    pub elements: usize,
    pub nodes: usize,
    /// Smallest element quality (1 − equiangular skew); 0 for an empty mesh.
    pub quality_min: f64,
    pub quality_mean: f64,
    pub regions: BTreeMap<String, RegionStats>,
}

/// Counts, quality and per-region figures of `mesh`.
pub fn stats(mesh: &TriMesh) -> MeshStats {
    let q = element_quality(mesh);
    let mut regions: BTreeMap<String, RegionStats> = mesh
        .regions
        .iter()
        .map(|r| {
            (
                r.name.clone(),
                RegionStats {
                    elements: 0,
                    area_m2: 0.0,
                },
            )
        })
        .collect();
    for (t, &r) in mesh.triangle_region.iter().enumerate() {
        if let Some(s) = mesh
            .regions
            .get(r)
            .and_then(|info| regions.get_mut(&info.name))
        {
            s.elements += 1;
            s.area_m2 += mesh.triangle_area_m2(t);
        }
    }
    MeshStats {
        elements: mesh.triangles.len(),
        nodes: mesh.nodes.len(),
        quality_min: if q.is_empty() {
            0.0
        } else {
            q.iter().copied().fold(f64::INFINITY, f64::min)
        },
        quality_mean: if q.is_empty() {
            0.0
        } else {
            q.iter().sum::<f64>() / q.len() as f64
        },
        regions,
    }
}
