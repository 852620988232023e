//! Typed errors of the FSI solver.

use crate::fem::SolveError;

use super::params::ParamError;

/// Everything that can stop a simulation.
#[derive(Debug, thiserror::Error)]
pub enum FsiError {
    #[error("invalid parameters: {0}")]
    Params(#[from] ParamError),
    #[error("invalid mesh: {0}")]
    BadMesh(String),
    #[error("triangle {triangle} is degenerate or inverted (det J ≤ 0)")]
    DegenerateElement { triangle: usize },
    #[error("linear solver: {0}")]
    Solve(#[from] SolveError),
    #[error("simulation diverged at t = {t_s:.6} s (step {step}) in region `{region}`: {reason}")]
    Diverged {
        t_s: f64,
        step: usize,
        region: String,
        reason: String,
    },
    #[error("cancelled at t = {t_s:.6} s (step {step})")]
    Cancelled { t_s: f64, step: usize },
    #[error("steady solver did not converge in {iterations} iterations (residual {residual:.3e})")]
    NotConverged { iterations: usize, residual: f64 },
}
