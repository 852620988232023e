//! The mesh a scene asks for: its Gmsh file when `mesh.import` is set
//! (relative to the scene's folder), else the built-in eye.

use super::{MeshError, TriMesh, generate_eye_mesh, gmsh};
use crate::progress::Progress;
use crate::scene::{MeshPreset, Scene};
use std::path::Path;

/// Mesh of `scene` with `preset` (ignored for an imported mesh); `scene_dir`
/// resolves a relative `mesh.import` path.
pub fn mesh_for_scene(
    scene: &Scene,
    scene_dir: &Path,
    preset: MeshPreset,
    progress: &Progress,
) -> Result<TriMesh, MeshError> {
    match &scene.mesh.import {
        Some(file) => {
            progress.report(0.0, "mesh: reading Gmsh file");
            let mesh = gmsh::read_msh_file(&scene_dir.join(file))?;
            progress.report(1.0, "mesh: done");
            Ok(mesh)
        }
        None => generate_eye_mesh(scene, preset, progress),
    }
}
