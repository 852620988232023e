//! Bounded Levenberg–Marquardt on the unit box `z ∈ [0, 1]^n`.
//!
//! Each iteration solves, over the free parameters not held at a bound,
//!
//! ```text
//! (JᵀJ + λ D) δ = −Jᵀ r,      D = diag(JᵀJ) (floored at 1e-12·max diag)
//! ```
//!
//! and tries the projected step `s = clamp(z + δ) − z`. The gain ratio
//! `ρ = (χ² − χ²(z + s)) / (‖r‖² − ‖r + J s‖²)` accepts the step when
//! `ρ > 1e-4`, then `λ ← λ·max(1/3, 1 − (2ρ − 1)³)` (Nielsen's update);
//! otherwise `λ ← λ·ν, ν ← 2ν`. A parameter at a bound whose gradient points
//! out of the box is held (active set) for that iteration. A trial point where
//! the model fails or predicts NaN is a rejected step.
//!
//! Stops ([`StopReason`]): gradient — `max_j |J_jᵀ r| / (‖J_j‖ ‖r‖) ≤ gtol`
//! over the inactive parameters (MINPACK's cosine test); step —
//! `‖s‖∞ ≤ xtol`; χ² change — an accepted step with actual and predicted
//! relative decrease both `≤ ftol`; Gauss–Newton decrement — the decrease
//! an undamped Gauss–Newton step would still bring, `gᵀ(JᵀJ)⁻¹g` over the
//! inactive parameters, is `≤ chi2_red_tol·χ²/ν` (ν = data − parameters):
//! the optimum is then nearer than `√chi2_red_tol` standard errors (the
//! covariance's metric, s² = χ²/ν) in every direction, so further
//! iterations cannot change a reported value or interval; zero residual;
//! the evaluation budget; no progress (λ > 1e16).

use super::objective::{Difference, EvalError, Objective};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Levenberg–Marquardt settings; every field states its default.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LmOptions {
    /// Gradient cosine tolerance (default 1e-10).
    pub gtol: f64,
    /// Step tolerance in box fractions (default 1e-10).
    pub xtol: f64,
    /// Relative χ² change tolerance (default 1e-12).
    pub ftol: f64,
    /// Gauss–Newton decrement tolerance in units of the current χ²/ν
    /// (default 1e-8: within 10⁻⁴ standard errors; 0 = off): see the
    /// module doc.
    pub chi2_red_tol: f64,
    /// Initial damping λ relative to diag(JᵀJ) (default 1e-3).
    pub lambda0: f64,
    /// Jacobian scheme (default central).
    pub difference: Difference,
    /// Finite-difference step as a fraction of the box (default 1e-5).
    pub step_z: f64,
    /// Hard cap on iterations (default 500; the evaluation budget usually ends first).
    pub max_iterations: usize,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            gtol: 1e-10,
            xtol: 1e-10,
            ftol: 1e-12,
            chi2_red_tol: 1e-8,
            lambda0: 1e-3,
            difference: Difference::Central,
            step_z: 1e-5,
            max_iterations: 500,
        }
    }
}

/// Why the optimiser stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    Gradient,
    Step,
    ChiSquareChange,
    /// The Gauss–Newton decrement fell below `chi2_red_tol·χ²/ν`.
    Decrement,
    ZeroResidual,
    MaxEvaluations,
    MaxIterations,
    NoProgress,
    /// No free parameter (a profile of a one-parameter fit).
    NothingFree,
}

impl StopReason {
    /// True for the stops that mean "converged".
    pub fn converged(self) -> bool {
        matches!(
            self,
            StopReason::Gradient
                | StopReason::Step
                | StopReason::ChiSquareChange
                | StopReason::Decrement
                | StopReason::ZeroResidual
                | StopReason::NothingFree
        )
    }
}

/// Result of one LM run.
#[derive(Clone, Debug)]
pub(crate) struct LmResult {
    pub z: Vec<f64>,
    pub chi2: f64,
    pub residuals: Vec<f64>,
    pub iterations: usize,
    pub stop: StopReason,
}

/// Fatal failures of an LM run (at its starting point, or a cancel).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LmError {
    Start(EvalError),
    Jacobian(EvalError),
    Cancelled,
}

fn fatal(e: EvalError, wrap: fn(EvalError) -> LmError) -> LmError {
    match e {
        EvalError::Cancelled => LmError::Cancelled,
        e => wrap(e),
    }
}

/// Minimise `χ²(z)` over `free` (others held at `z0`), from `z0`.
pub(crate) fn levenberg_marquardt(
    obj: &Objective,
    z0: &[f64],
    free: &[usize],
    opts: &LmOptions,
) -> Result<LmResult, LmError> {
    let mut z: Vec<f64> = z0.iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let (mut chi2, mut r) = obj.chi2(&z).map_err(|e| fatal(e, LmError::Start))?;
    let done = |z: Vec<f64>, chi2, r, iterations, stop| {
        Ok(LmResult {
            z,
            chi2,
            residuals: r,
            iterations,
            stop,
        })
    };
    if free.is_empty() {
        return done(z, chi2, r, 0, StopReason::NothingFree);
    }
    let nf = free.len();
    let dof = r.len().saturating_sub(z.len()).max(1) as f64;
    let mut lambda = opts.lambda0;
    let mut nu = 2.0;
    let mut iterations = 0;
    loop {
        if chi2 <= f64::MIN_POSITIVE {
            return done(z, chi2, r, iterations, StopReason::ZeroResidual);
        }
        if iterations >= opts.max_iterations {
            return done(z, chi2, r, iterations, StopReason::MaxIterations);
        }
        iterations += 1;
        // A new Jacobian after every accepted step.
        let jac: DMatrix<f64> = match obj.jacobian(&z, &r, free, opts.difference, opts.step_z) {
            Ok(j) => j,
            Err(EvalError::Budget) => {
                return done(z, chi2, r, iterations, StopReason::MaxEvaluations);
            }
            Err(e) => return Err(fatal(e, LmError::Jacobian)),
        };
        let rv = DVector::from_column_slice(&r);
        let g = jac.tr_mul(&rv);
        let a = jac.tr_mul(&jac);
        // Active set: at a bound with the descent direction (−g) pointing out.
        let inactive: Vec<usize> = (0..nf)
            .filter(|&k| {
                let zj = z[free[k]];
                !((zj <= 0.0 && g[k] > 0.0) || (zj >= 1.0 && g[k] < 0.0))
            })
            .collect();
        let r_norm = rv.norm();
        let cosine = inactive
            .iter()
            .map(|&k| {
                let cn = jac.column(k).norm();
                if cn > 0.0 {
                    g[k].abs() / (cn * r_norm)
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max);
        if inactive.is_empty() || cosine <= opts.gtol {
            return done(z, chi2, r, iterations, StopReason::Gradient);
        }
        let m = inactive.len();
        if gauss_newton_decrement(&a, &g, &inactive)
            .is_some_and(|d| d <= opts.chi2_red_tol * chi2 / dof)
        {
            return done(z, chi2, r, iterations, StopReason::Decrement);
        }
        let diag_max = inactive.iter().map(|&k| a[(k, k)]).fold(0.0, f64::max);
        let floor = (1e-12 * diag_max).max(f64::MIN_POSITIVE);
        // Inner loop: raise λ until a step is accepted.
        loop {
            let mut lhs = DMatrix::zeros(m, m);
            let mut rhs = DVector::zeros(m);
            for (p, &kp) in inactive.iter().enumerate() {
                rhs[p] = -g[kp];
                for (q, &kq) in inactive.iter().enumerate() {
                    lhs[(p, q)] = a[(kp, kq)];
                }
                lhs[(p, p)] += lambda * a[(kp, kp)].max(floor);
            }
            let Some(delta) = lhs.cholesky().map(|c| c.solve(&rhs)) else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > 1e16 {
                    return done(z, chi2, r, iterations, StopReason::NoProgress);
                }
                continue;
            };
            let mut z_trial = z.clone();
            let mut s = DVector::zeros(nf);
            for (p, &k) in inactive.iter().enumerate() {
                let j = free[k];
                z_trial[j] = (z[j] + delta[p]).clamp(0.0, 1.0);
                s[k] = z_trial[j] - z[j];
            }
            if s.amax() <= opts.xtol {
                return done(z, chi2, r, iterations, StopReason::Step);
            }
            let js = &jac * &s;
            let predicted = chi2 - (&rv + &js).norm_squared();
            let trial = obj.chi2(&z_trial);
            let (chi2_trial, r_trial) = match trial {
                Ok(v) => v,
                Err(EvalError::Budget) => {
                    return done(z, chi2, r, iterations, StopReason::MaxEvaluations);
                }
                Err(EvalError::Cancelled) => return Err(LmError::Cancelled),
                Err(_) => (f64::INFINITY, Vec::new()), // failed point: reject the step
            };
            let actual = chi2 - chi2_trial;
            let rho = if predicted > 0.0 {
                actual / predicted
            } else {
                -1.0
            };
            if rho > 1e-4 && chi2_trial.is_finite() {
                let small = actual <= opts.ftol * chi2 && predicted <= opts.ftol * chi2;
                z = z_trial;
                chi2 = chi2_trial;
                r = r_trial;
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if small {
                    return done(z, chi2, r, iterations, StopReason::ChiSquareChange);
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            if lambda > 1e16 {
                return done(z, chi2, r, iterations, StopReason::NoProgress);
            }
        }
    }
}

/// `gᵀ A⁻¹ g` over the `inactive` rows and columns of `A = JᵀJ`: the χ²
/// decrease of the full Gauss–Newton step. `None` when that block is not
/// positive definite (the decrement test is then skipped).
fn gauss_newton_decrement(a: &DMatrix<f64>, g: &DVector<f64>, inactive: &[usize]) -> Option<f64> {
    let m = inactive.len();
    let block = DMatrix::from_fn(m, m, |p, q| a[(inactive[p], inactive[q])]);
    let rhs = DVector::from_fn(m, |p, _| g[inactive[p]]);
    let solved = block.cholesky()?.solve(&rhs);
    let d = rhs.dot(&solved);
    d.is_finite().then_some(d)
}
