//! The weighted residual vector as a function of the unit-box coordinates
//! `z ∈ [0, 1]^n`, with its finite-difference Jacobian.
//!
//! `r(z)_i = (m_i(x(z)) − y_i)/σ_i`, `x_j = from_unit_j(z_j)` (see
//! [`ParamSpec`]). Every model call goes through [`Objective::residuals`],
//! which polls cancellation, counts evaluations against the budget and turns
//! non-finite predictions into [`EvalError::NonFinite`].
//!
//! Jacobian, column `j` (only the free parameters):
//! central `(r(z + h e_j) − r(z − h e_j))/(2h)` or forward `(r(z + h e_j) − r(z))/h`,
//! `h` a fraction of the box (default 1e-5); one-sided into the box at a
//! bound, and the other side if a step fails.

use super::model::{FitModel, FitModelError};
use super::param::ParamSpec;
use super::target::Target;
use crate::progress::Progress;
use nalgebra::DMatrix;
use std::cell::{Cell, RefCell};

/// Finite-difference scheme for the Jacobian.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Difference {
    /// `n` extra evaluations per Jacobian, error O(h).
    Forward,
    /// `2n` extra evaluations per Jacobian, error O(h²).
    Central,
}

/// Why one evaluation of the residuals failed.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum EvalError {
    Model(FitModelError),
    NonFinite { output: usize, value: f64 },
    Cancelled,
    Budget,
}

/// Model + target + parameter boxes, seen from the unit box.
pub(crate) struct Objective<'a> {
    pub model: &'a dyn FitModel,
    pub target: &'a Target,
    pub specs: &'a [ParamSpec],
    pub progress: &'a Progress<'a>,
    pub max_evaluations: Cell<usize>,
    pub evaluations: Cell<usize>,
    /// Huber threshold on the weighted residuals, when the loss is robust
    /// (`fit::robust`); `None` = least squares.
    pub huber_threshold: Cell<Option<f64>>,
    prediction: RefCell<Vec<f64>>,
}

impl<'a> Objective<'a> {
    pub fn new(
        model: &'a dyn FitModel,
        target: &'a Target,
        specs: &'a [ParamSpec],
        progress: &'a Progress<'a>,
        max_evaluations: usize,
    ) -> Self {
        Self {
            model,
            target,
            specs,
            progress,
            max_evaluations: Cell::new(max_evaluations),
            evaluations: Cell::new(0),
            huber_threshold: Cell::new(None),
            prediction: RefCell::new(vec![0.0; target.len()]),
        }
    }

    /// Allow `more` evaluations beyond those done so far.
    pub fn extend_budget(&self, more: usize) {
        self.max_evaluations
            .set(self.evaluations.get().saturating_add(more));
    }

    pub fn n_data(&self) -> usize {
        self.target.len()
    }

    /// SI parameter vector of `z`.
    pub fn x_of(&self, z: &[f64]) -> Vec<f64> {
        self.specs
            .iter()
            .zip(z)
            .map(|(s, &z)| s.from_unit(z))
            .collect()
    }

    /// Weighted residuals at `z` into `r` (Huber-transformed when the
    /// loss is robust).
    pub fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        if self.progress.check().is_err() {
            return Err(EvalError::Cancelled);
        }
        if self.evaluations.get() >= self.max_evaluations.get() {
            return Err(EvalError::Budget);
        }
        self.evaluations.set(self.evaluations.get() + 1);
        let x = self.x_of(z);
        let mut m = self.prediction.borrow_mut();
        m.iter_mut().for_each(|v| *v = f64::NAN);
        self.model.evaluate(&x, &mut m).map_err(|e| match e {
            FitModelError::Cancelled => EvalError::Cancelled,
            e => EvalError::Model(e),
        })?;
        if let Some((output, &value)) = m.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(EvalError::NonFinite { output, value });
        }
        self.target.residuals(&m, r);
        if let Some(k) = self.huber_threshold.get() {
            super::robust::huberise(r, k);
        }
        Ok(())
    }

    /// `χ²(z)` (allocates; for seeds and profiles).
    pub fn chi2(&self, z: &[f64]) -> Result<(f64, Vec<f64>), EvalError> {
        let mut r = vec![0.0; self.n_data()];
        self.residuals(z, &mut r)?;
        Ok((r.iter().map(|v| v * v).sum(), r))
    }

    /// Jacobian `∂r/∂z_j` for `j` in `free` (columns in that order), at `z` with residuals `r0`.
    pub fn jacobian(
        &self,
        z: &[f64],
        r0: &[f64],
        free: &[usize],
        scheme: Difference,
        h: f64,
    ) -> Result<DMatrix<f64>, EvalError> {
        let n = self.n_data();
        let mut jac = DMatrix::zeros(n, free.len());
        let mut zp = z.to_vec();
        let mut rp = vec![0.0; n];
        let mut rm = vec![0.0; n];
        for (col, &j) in free.iter().enumerate() {
            let zj = z[j];
            let up_ok = zj + h <= 1.0;
            let down_ok = zj - h >= 0.0;
            let mut eval = |zt: f64, out: &mut [f64]| {
                zp[j] = zt;
                let res = self.residuals(&zp, out);
                zp[j] = zj;
                res
            };
            let column: Vec<f64> = match (scheme, up_ok, down_ok) {
                (Difference::Central, true, true) => {
                    eval(zj + h, &mut rp)?;
                    eval(zj - h, &mut rm)?;
                    (0..n).map(|i| (rp[i] - rm[i]) / (2.0 * h)).collect()
                }
                _ => {
                    // One-sided: forward if possible, else backward; the other side if it fails.
                    let forward = if up_ok {
                        Some(eval(zj + h, &mut rp))
                    } else {
                        None
                    };
                    let step = match forward {
                        Some(Ok(())) => h,
                        Some(Err(e @ (EvalError::Cancelled | EvalError::Budget))) => return Err(e),
                        Some(Err(e)) if !down_ok => return Err(e),
                        _ => {
                            eval(zj - h, &mut rp)?;
                            -h
                        }
                    };
                    (0..n).map(|i| (rp[i] - r0[i]) / step).collect()
                }
            };
            jac.set_column(col, &nalgebra::DVector::from_vec(column));
        }
        Ok(jac)
    }
}
