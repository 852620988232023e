//! The reduced step matrix at **any** damping level without a
//! refactorisation: exact implicit Kelvin–Voigt damping at `C(t^{n+θ})`
//! in every step, for the fast parametric model.
//!
//! Why: the tolerance band of [`crate::fsi::damping_band`] refactorises
//! the step matrix when C(t) leaves a band, at a step chosen by a
//! comparison. Move a damping control point a little and a switch moves
//! by one step: the trace jumps (measured on the porcine box: a step of
//! 0.0036 µm RMS between C_min 7.32 and 7.37 Pa·s where the neighbouring
//! 0.2 % steps of C_min move it by 0.010 µm), so the fit's χ² has steps in
//! C_min, finite differences across them are wrong, and the profile and
//! Wald intervals disagree (docs/fits.md). With this solve the trace is a
//! smooth function of the damping (tested, `tests/fit_full_chain.rs`).
//!
//! How: the reduced step matrix is `S(η) = S₀ + θηD_r` with
//! `S₀ = I/Δt + θA_r + θ²Δt K_r` symmetric positive definite and `D_r`
//! symmetric positive semi-definite. With `S₀ = LLᵀ` and the eigen-
//! decomposition `L⁻¹D_rL⁻ᵀ = QΛQᵀ` (Λ ≥ 0),
//!
//! ```text
//! S(η)⁻¹ = T (I + θηΛ)⁻¹ Tᵀ,   T = L⁻ᵀQ
//! ```
//!
//! so one decomposition per parameter point (≈ 10 r³ flops) serves every
//! level, and a solve is two r×r products and a diagonal scaling. The
//! scheme is then the θ-method with the damping fully implicit (no
//! explicit remainder); it differs from the band scheme of the full model
//! by the band's splitting error, measured at 0.06 % RMS of the camera
//! trace on the porcine box (tolerance 0.5; docs/fits.md).

use nalgebra::{DMatrix, DVector};

use super::super::error::FsiError;
use super::dense;
use super::error::ReducedError;
use super::kernels::matvec;
use super::project::ReducedOperators;

/// `S(η)⁻¹` for every η ≥ 0 (see the module doc).
#[derive(Clone, Debug)]
pub(super) struct ModalStepSolve {
    /// `T = L⁻ᵀQ` (r × r).
    t: DMatrix<f64>,
    /// `Tᵀ`, kept so both products run down contiguous columns.
    t_transposed: DMatrix<f64>,
    /// The eigenvalues Λ of `L⁻¹D_rL⁻ᵀ` (clamped at 0: round-off).
    lambda: DVector<f64>,
    theta: f64,
}

impl ModalStepSolve {
    /// The decomposition of the step matrix of `ops` at step `dt_s`, θ.
    pub(super) fn new(ops: &ReducedOperators, dt_s: f64, theta: f64) -> Result<Self, FsiError> {
        let r = ops.a.nrows();
        let s0 = DMatrix::<f64>::identity(r, r) / dt_s
            + theta * &ops.a
            + (theta * theta * dt_s) * &ops.k;
        let l = s0
            .cholesky()
            .ok_or(ReducedError::StepMatrixIndefinite { level_pa_s: 0.0 })?
            .l();
        let x = l
            .solve_lower_triangular(&ops.d)
            .ok_or(ReducedError::StepMatrixIndefinite { level_pa_s: 0.0 })?;
        // L⁻¹ D L⁻ᵀ = L⁻¹ (L⁻¹ D)ᵀ, D symmetric
        let mut c = l
            .solve_lower_triangular(&x.transpose())
            .ok_or(ReducedError::StepMatrixIndefinite { level_pa_s: 0.0 })?;
        c = 0.5 * (&c + c.transpose());
        let (eigenvalues, eigenvectors) =
            dense::symmetric_eigen(&c).ok_or(ReducedError::EigenNotConverged {
                what: "damping pencil",
            })?;
        let t = l
            .transpose()
            .solve_upper_triangular(&eigenvectors)
            .ok_or(ReducedError::StepMatrixIndefinite { level_pa_s: 0.0 })?;
        let lambda = eigenvalues.map(|x| x.max(0.0));
        Ok(Self {
            t_transposed: t.transpose(),
            t,
            lambda,
            theta,
        })
    }

    /// `rhs ← S(η)⁻¹ rhs`, `scratch` of the same length.
    pub(super) fn solve(&self, eta_pa_s: f64, rhs: &mut DVector<f64>, scratch: &mut DVector<f64>) {
        matvec(&self.t_transposed, rhs, scratch);
        let te = self.theta * eta_pa_s;
        for (y, &l) in scratch.iter_mut().zip(self.lambda.iter()) {
            *y /= 1.0 + te * l;
        }
        matvec(&self.t, scratch, rhs);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fsi::reduced::stepper::step_matrix;

    fn symmetric(n: usize, seed: usize, psd_rank: usize) -> DMatrix<f64> {
        let b = DMatrix::<f64>::from_fn(n, psd_rank, |i, j| {
            (((i * 7 + j * 13 + seed * 5) % 17) as f64 / 17.0 - 0.5) * (1.0 + i as f64 * 0.1)
        });
        &b * b.transpose()
    }

    /// The modal solve equals a Cholesky solve of `S(η)` at levels over
    /// five decades, with a rank-deficient `D_r` (damping in a few
    /// regions only).
    #[test]
    fn the_modal_solve_is_the_step_matrix_inverse_at_every_level() {
        let n = 23;
        let ops = ReducedOperators {
            a: symmetric(n, 1, n) * 1e-2,
            d: symmetric(n, 2, 6),
            k: symmetric(n, 3, n) * 1e5 + DMatrix::identity(n, n),
            g: DMatrix::zeros(n, n),
            f_alpha: DVector::zeros(n),
            f_centrifugal: DVector::zeros(n),
            fluid_divergence_rel: 0.0,
            solid_pressure: DMatrix::zeros(0, n),
        };
        let (dt, th) = (1e-4, 0.5);
        let modal = ModalStepSolve::new(&ops, dt, th).unwrap();
        let rhs = DVector::<f64>::from_fn(n, |i, _| (i as f64 * 0.37).sin() + 0.2);
        let mut scratch = DVector::zeros(n);
        for eta in [0.0, 0.05, 5.0, 400.0, 5e3] {
            let mut x = rhs.clone();
            modal.solve(eta, &mut x, &mut scratch);
            let reference = step_matrix(&ops, dt, th, eta).unwrap().solve(&rhs);
            let err = (&x - &reference).amax() / reference.amax();
            assert!(err < 1e-10, "η {eta}: relative error {err:e}");
        }
    }
}
