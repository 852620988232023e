//! The one place where the app asks the core for a mesh: scene in, view data
//! out. Everything here is a call into `overshoot-core`; the GUI computes no
//! geometry or quality of its own.

use overshoot_core::mesh::TriMesh;
use overshoot_core::progress::Progress;
use overshoot_core::scene::Scene;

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

/// Check that `scene` builds as an eye (beyond `Scene::validate`'s ranges);
/// the message names the reason.
pub fn check_geometry(scene: &Scene) -> Result<(), String> {
    backend::check_geometry(scene)
}

/// Mesh `scene` with its own mesh settings, reporting to `progress`.
pub fn build(scene: &Scene, progress: &Progress) -> Result<MeshProduct, BuildError> {
    let started = std::time::Instant::now();
    let mut product = backend::build(scene, progress)?;
    product.seconds = started.elapsed().as_secs_f64();
    Ok(product)
}

mod backend {
    //! DEVELOPMENT STAND-IN until `overshoot_core::mesh::generate_eye_mesh`
    //! lands on main: a hand-built disc mesh scaled by the scene's globe, so
    //! the shell can be exercised. Replaced by the core calls on merge.
    use super::*;
    use overshoot_core::mesh::{RegionInfo, RegionKind};

    pub fn check_geometry(_scene: &Scene) -> Result<(), String> {
        Ok(())
    }

    pub fn build(scene: &Scene, progress: &Progress) -> Result<MeshProduct, BuildError> {
        let r_out = scene.geometry.sclera_outer_radius.si();
        let r_in = r_out - scene.geometry.sclera_thickness.si();
        let rings = 12usize;
        let sectors = 48usize;
        let mut mesh = TriMesh {
            regions: vec![
                RegionInfo {
                    name: "vitreous".into(),
                    kind: RegionKind::Fluid,
                },
                RegionInfo {
                    name: "sclera".into(),
                    kind: RegionKind::Rigid,
                },
            ],
            ..TriMesh::default()
        };
        mesh.nodes.push([0.0, 0.0].into());
        for ring in 1..=rings {
            let r = if ring == rings {
                r_out
            } else {
                r_in * ring as f64 / (rings - 1) as f64
            };
            for k in 0..sectors {
                let a = std::f64::consts::TAU * k as f64 / sectors as f64;
                mesh.nodes.push([r * a.cos(), r * a.sin()].into());
            }
        }
        let id = |ring: usize, k: usize| 1 + (ring - 1) * sectors + k % sectors;
        for ring in 1..=rings {
            progress.report(ring as f64 / rings as f64, "stand-in mesh");
            if progress.check().is_err() {
                return Err(BuildError::Cancelled);
            }
            let region = usize::from(ring == rings);
            for k in 0..sectors {
                if ring == 1 {
                    mesh.triangles.push([0, id(1, k), id(1, k + 1)]);
                    mesh.triangle_region.push(region);
                } else {
                    let (a, b, c, d) = (
                        id(ring - 1, k),
                        id(ring, k),
                        id(ring, k + 1),
                        id(ring - 1, k + 1),
                    );
                    mesh.triangles.push([a, b, c]);
                    mesh.triangles.push([a, c, d]);
                    mesh.triangle_region.push(region);
                    mesh.triangle_region.push(region);
                }
            }
        }
        let quality = vec![1.0; mesh.triangles.len()];
        let summary = MeshSummary {
            elements: mesh.triangles.len(),
            nodes: mesh.nodes.len(),
            quality_min: 1.0,
            quality_mean: 1.0,
            regions: mesh
                .regions
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    (
                        r.name.clone(),
                        mesh.triangle_region.iter().filter(|&&t| t == i).count(),
                    )
                })
                .collect(),
        };
        Ok(MeshProduct {
            mesh,
            quality,
            summary,
            probes: Vec::new(),
            rotation_centre: None,
            seconds: 0.0,
        })
    }
}
