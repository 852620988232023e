//! Typed errors of the FSI solver.

use crate::fem::SolveError;

use super::params::ParamError;
pub use super::reduced::error::ReducedError;

/// Everything that can stop a simulation.
#[derive(Debug, thiserror::Error)]
pub enum FsiError {
    #[error("invalid parameters: {0}")]
    Params(#[from] ParamError),
    #[error("invalid mesh: {0}")]
    BadMesh(String),
    #[error("triangle {triangle} is degenerate or inverted (det J ≤ 0)")]
    DegenerateElement { triangle: usize },
    /// The message carries the cause; it is not also the `source()` (that
    /// printed it twice in `anyhow` chains).
    #[error("linear solver: {0}")]
    Solve(SolveError),
    #[error("simulation diverged at t = {t_s:.6} s (step {step}) in region `{region}`: {reason}")]
    Diverged {
        t_s: f64,
        step: usize,
        region: String,
        reason: String,
    },
    #[error("cancelled at t = {t_s:.6} s (step {step})")]
    Cancelled { t_s: f64, step: usize },
    /// The reduced-order model cannot represent this scene or run, or
    /// failed to build (printed with its cause, which is not also the
    /// `source()`).
    #[error("reduced-order model: {0}")]
    Reduced(ReducedError),
    /// A model term (`fsi::terms`) that is inconsistently declared.
    #[error("model term `{term}` applies a load but books no energy flow for it")]
    TermWithoutFlow { term: &'static str },
    #[error("steady solver did not converge in {iterations} iterations (residual {residual:.3e})")]
    NotConverged { iterations: usize, residual: f64 },
}

impl From<ReducedError> for FsiError {
    fn from(e: ReducedError) -> Self {
        Self::Reduced(e)
    }
}

impl From<SolveError> for FsiError {
    fn from(e: SolveError) -> Self {
        Self::Solve(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_solver_error_is_printed_once() {
        let e = FsiError::from(SolveError::NonFinite);
        let text = e.to_string();
        assert!(text.starts_with("linear solver: "), "{text}");
        // a chain printer (anyhow's `{:#}`) would repeat a source
        assert!(std::error::Error::source(&e).is_none());
    }
}
