//! Why the reduced-order and fast parametric models refuse or fail, as
//! data (`FsiError::Reduced` carries one).

use super::parametric::PointError;
use crate::fem::SolveError;

#[derive(Debug, thiserror::Error)]
pub enum ReducedError {
    /// The scene or run has something the reduced model does not represent.
    #[error("{what}; run the full solver")]
    OutOfScope { what: &'static str },
    #[error(
        "states per sequence must be ≥ 1, the tolerance in (0, 1) and the shift multiples finite and > 0, at least one (got {states_per_sequence}, {rel_tol}, {shift_steps:?})"
    )]
    BadOptions {
        states_per_sequence: usize,
        rel_tol: f64,
        shift_steps: Vec<f64>,
    },
    #[error("damping level {level_pa_s} Pa·s is not finite and ≥ 0")]
    BadDampingLevel { level_pa_s: f64 },
    #[error("the Krylov vectors are all zero: the loads do not move anything")]
    NothingMoves,
    #[error("the reduced basis lost its rank in re-orthonormalisation")]
    BasisRankLost,
    #[error("singular Cholesky factor of the basis")]
    SingularBasisFactor,
    #[error("the eigen-decomposition of the {what} did not converge")]
    EigenNotConverged { what: &'static str },
    #[error("the {task} thread panicked")]
    ThreadPanicked { task: &'static str },
    #[error("solid pressure unknown {unknown} has no positive mass (1/λ = 0?)")]
    NoSolidPressureMass { unknown: usize },
    #[error("the solid pressure mass solve did not converge in {iterations} iterations")]
    PressureMassSolve { iterations: usize },
    /// Printed with its cause (not also a `source()`, to print it once).
    #[error("the fluid divergence projector could not be factorised: {0}")]
    DivergenceProjector(SolveError),
    #[error("the reduced step matrix at damping level {level_pa_s} Pa·s is not positive definite")]
    StepMatrixIndefinite { level_pa_s: f64 },
    #[error("parameter box: need 0 < E_lo ≤ E_hi, 0 ≤ s_lo ≤ s_hi, 0 ≤ C_lo ≤ C_hi (got {detail})")]
    BadBox { detail: String },
    #[error("the fast model needs the zonule regions and at least one training point")]
    MissingInputs,
    #[error("no training snapshots")]
    NoSnapshots,
    #[error("the training runs did not move (all snapshots zero)")]
    StillSnapshots,
    /// A parameter point the fast model cannot take.
    #[error("{0}")]
    Point(PointError),
}

impl From<PointError> for ReducedError {
    fn from(e: PointError) -> Self {
        Self::Point(e)
    }
}
