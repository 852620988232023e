//! Typed errors of the forward model, each with its source.

use crate::fsi::FsiError;
use crate::geometry::GeometryError;
use crate::mesh::MeshError;
use crate::optics::OpticsError;
use crate::signal::SignalError;

/// Why the forward model could not start, or what it produced is unusable.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("meshing: {0}")]
    Mesh(#[from] MeshError),
    #[error("geometry: {0}")]
    Geometry(#[from] GeometryError),
    /// Parameter mapping or solver set-up (assembly, factorisation, basis).
    #[error("FSI set-up: {0}")]
    Setup(#[from] FsiError),
    #[error("optics: {0}")]
    Optics(#[from] OpticsError),
    #[error("trace: {0}")]
    Signal(#[from] SignalError),
    #[error("override {name} = {value}: {reason}")]
    BadOverride {
        name: &'static str,
        value: f64,
        reason: String,
    },
    #[error("the run produced no lens pose history (no lens region in the mesh?)")]
    NoLensPose,
    #[error("bad motion history: {0}")]
    BadMotion(String),
    #[error("cancelled at t = {t_s:.6} s")]
    Cancelled { t_s: f64 },
    /// The solver stopped mid-run (diverged, ...), with its message.
    #[error("the run stopped: {0}")]
    Stopped(String),
    #[error("camera: {0}")]
    BadCamera(String),
}
