//! The model interface the fit engine drives: any map from a parameter vector
//! (SI, in the order of the fit's [`ParamSpec`](super::ParamSpec)s) to the
//! predictions at the target's samples.
//!
//! The engine never looks inside a model. A forward FE run, a reduced-basis
//! model or a closed-form test function all implement [`FitModel`].
//! Cancellation and progress go through the core's
//! [`Progress`](crate::progress::Progress), polled before every evaluation; a
//! model that runs long inside one evaluation may poll it too and return
//! [`FitModelError::Cancelled`].

/// Why a model evaluation failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitModelError {
    /// The model cannot be evaluated at this point (solver diverged, geometry
    /// invalid, ...). During a search such a point is treated as a rejected
    /// step; at the starting point it ends the fit.
    #[error("model failed at this parameter point: {reason}")]
    Failed { reason: String },
    /// The caller cancelled the work.
    #[error("cancelled by the user")]
    Cancelled,
}

/// A parameter that only adds a constant to a block of the predictions
/// (a baseline offset): `prediction[outputs] += gain · x_si[param]`.
#[derive(Clone, Debug, PartialEq)]
pub struct AdditiveOffset {
    /// Index of the parameter in the fit's order.
    pub param: usize,
    /// The predictions it shifts.
    pub outputs: std::ops::Range<usize>,
    /// Prediction units per SI unit of the parameter.
    pub gain: f64,
}

/// A model the engine can fit: `evaluate(x_si, out)` writes `n_outputs()`
/// predictions, in the order of the target's samples.
pub trait FitModel {
    /// Number of predictions (must equal the target's length).
    fn n_outputs(&self) -> usize;

    /// Predictions at `x_si` (SI, one entry per fit parameter) into `out`
    /// (`out.len() == n_outputs()`). Non-finite values are caught by the engine.
    fn evaluate(&self, x_si: &[f64], out: &mut [f64]) -> Result<(), FitModelError>;

    /// The parameters that are additive offsets of a block of outputs: the
    /// global stage solves them in closed form at each design point instead
    /// of spreading design points over them. Default: none.
    fn additive_offsets(&self) -> Vec<AdditiveOffset> {
        Vec::new()
    }
}

/// Closures are models: `ClosureModel::new(n, |x, out| ...)`.
pub struct ClosureModel<F> {
    n_outputs: usize,
    f: F,
}

impl<F: Fn(&[f64], &mut [f64]) -> Result<(), FitModelError>> ClosureModel<F> {
    pub fn new(n_outputs: usize, f: F) -> Self {
        Self { n_outputs, f }
    }
}

impl<F: Fn(&[f64], &mut [f64]) -> Result<(), FitModelError>> FitModel for ClosureModel<F> {
    fn n_outputs(&self) -> usize {
        self.n_outputs
    }
    fn evaluate(&self, x_si: &[f64], out: &mut [f64]) -> Result<(), FitModelError> {
        (self.f)(x_si, out)
    }
}
