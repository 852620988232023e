//! Optics errors: bad scene values, rays that miss, solvers that fail.
//! Every variant carries the data needed to say what went wrong.

use super::trace::PurkinjeImage;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum OpticsError {
    /// A scene value that cannot build the optical model.
    #[error("optics: cannot build the optical model: {field}: {reason}")]
    InvalidGeometry { field: String, reason: String },
    /// The scene names a tilt pivot the optical model does not know.
    #[error(
        "optics: tilt pivot '{0}' is not a probe point (A corneal apex, B posterior corneal apex, C lens centre, D anterior lens vertex, E posterior lens vertex)"
    )]
    UnsupportedPivot(String),
    /// A caller-supplied number is outside what the model accepts.
    #[error("optics: {name} = {value} is out of range: {allowed}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// No camera-accepted ray was found for one LED and one Purkinje image.
    #[error(
        "optics: no ray from LED {led} forms {image:?}: {reason} (after {iterations} iterations, residual {residual_m:.3e} m)"
    )]
    NoConvergence {
        led: usize,
        image: PurkinjeImage,
        iterations: usize,
        residual_m: f64,
        reason: &'static str,
    },
    /// Too few spots of one image to fit a circle through them.
    #[error("optics: {image:?} has {found} spots, a circle needs at least 3 non-collinear ones")]
    TooFewSpots { image: PurkinjeImage, found: usize },
    /// The plane sweep had too few valid poses to fit.
    #[error("optics: the plane fit needs at least 4 poses with P1 and P4, got {0}")]
    TooFewPoses(usize),
    /// Writing rendered frames or metadata failed.
    #[error("optics: cannot write {path}: {message}")]
    Write { path: String, message: String },
}
