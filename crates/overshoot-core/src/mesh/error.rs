//! Why a mesh could not be made, read or written.

use crate::geometry::GeometryError;
use crate::progress::Cancelled;
use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum MeshError {
    /// The scene's geometry cannot be built.
    #[error("geometry: {0}")]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
    /// The triangulator refused the boundary (e.g. overlapping curves).
    #[error("triangulation failed: {0}")]
    Triangulation(String),
    /// A mesh breaks one of the [`super::TriMesh`] invariants.
    #[error("invalid mesh: {0}")]
    Invalid(String),
    /// A malformed Gmsh file, with the 1-based line of the problem.
    #[error("{}:{line}: {message}", path.display())]
    Gmsh {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("cannot read or write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}
