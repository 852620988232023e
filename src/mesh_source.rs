//! The one place where the app asks the core for a mesh: scene in, view data
//! out. Everything here is a call into `overshoot-core`; the GUI computes no
//! geometry or quality of its own.

use overshoot_core::mesh::TriMesh;
use overshoot_core::progress::Progress;
use overshoot_core::scene::Scene;
use std::path::{Path, PathBuf};

/// A named point the view labels (probe points A–E, the rotation centre).
#[derive(Clone, Debug, PartialEq)]
pub struct MarkedPoint {
    pub name: String,
    /// Position in the eye frame, metres.
    pub position_m: [f64; 2],
}

/// Mesh statistics for the status bar.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshSummary {
    pub elements: usize,
    pub nodes: usize,
    pub quality_min: f64,
    pub quality_mean: f64,
    /// Element count per region, in the mesh's region order.
    pub regions: Vec<(String, usize)>,
}

/// Everything the mesh view and the status bar show about one mesh.
#[derive(Clone, Debug)]
pub struct MeshProduct {
    pub mesh: TriMesh,
    /// Element quality (equiangular skew, 1 = equilateral), one per triangle.
    pub quality: Vec<f64>,
    pub summary: MeshSummary,
    /// Probe points A–E.
    pub probes: Vec<MarkedPoint>,
    /// The centre the eye rotates about.
    pub rotation_centre: Option<MarkedPoint>,
    /// Wall-clock time the core took, seconds.
    pub seconds: f64,
}

/// Why no mesh came out.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildError {
    Cancelled,
    Failed(String),
}

/// Mesh `scene` with its own mesh settings (or import the Gmsh file it
/// names, relative to `scene_dir`), reporting to `progress`.
pub fn build(
    scene: &Scene,
    scene_dir: Option<&Path>,
    progress: &Progress,
) -> Result<MeshProduct, BuildError> {
    let started = std::time::Instant::now();
    let mut product = backend::build(scene, scene_dir, progress)?;
    product.seconds = started.elapsed().as_secs_f64();
    Ok(product)
}

mod backend {
    //! The core calls: geometry, mesh generation (or a Gmsh import named by
    //! the scene), quality and statistics.
    use super::*;
    use overshoot_core::geometry::EyeGeometry;
    use overshoot_core::mesh::{self, MeshError};

    fn failed(error: MeshError) -> BuildError {
        match error {
            MeshError::Cancelled(_) => BuildError::Cancelled,
            other => BuildError::Failed(other.to_string()),
        }
    }

    pub fn build(
        scene: &Scene,
        scene_dir: Option<&Path>,
        progress: &Progress,
    ) -> Result<MeshProduct, BuildError> {
        let mesh = match &scene.mesh.import {
            Some(file) => {
                let path = scene_dir.map_or_else(|| PathBuf::from(file), |dir| dir.join(file));
                progress.report(0.0, "reading Gmsh mesh");
                mesh::gmsh::read_msh_file(&path).map_err(failed)?
            }
            None => mesh::generate_eye_mesh(scene, scene.mesh.preset, progress).map_err(failed)?,
        };
        progress.report(1.0, "mesh statistics");
        let quality = mesh::quality::element_quality(&mesh);
        let stats = mesh::stats(&mesh);
        let summary = MeshSummary {
            elements: stats.elements,
            nodes: stats.nodes,
            quality_min: stats.quality_min,
            quality_mean: stats.quality_mean,
            regions: mesh
                .regions
                .iter()
                .map(|r| {
                    let n = stats.regions.get(&r.name).map_or(0, |s| s.elements);
                    (r.name.clone(), n)
                })
                .collect(),
        };
        // Probe points and the rotation centre come from the parametric eye;
        // an imported mesh has none unless the scene's eye also builds.
        let (probes, rotation_centre) = match EyeGeometry::from_scene(scene) {
            Ok(g) if scene.mesh.import.is_none() => {
                let p = g.probes;
                let mark = |name: &str, x: f64, y: f64| MarkedPoint {
                    name: name.to_string(),
                    position_m: [x, y],
                };
                (
                    vec![
                        mark("A", p.a.x, p.a.y),
                        mark("B", p.b.x, p.b.y),
                        mark("C", p.c.x, p.c.y),
                        mark("D", p.d.x, p.d.y),
                        mark("E", p.e.x, p.e.y),
                    ],
                    Some(mark(
                        "rotation centre",
                        g.rotation_center.x,
                        g.rotation_center.y,
                    )),
                )
            }
            _ => (Vec::new(), None),
        };
        Ok(MeshProduct {
            mesh,
            quality,
            summary,
            probes,
            rotation_centre,
            seconds: 0.0,
        })
    }
}
