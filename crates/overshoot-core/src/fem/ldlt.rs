//! Sparse symmetric-indefinite LDLᵀ solves (faer 0.24 supernodal Cholesky
//! machinery) for the symmetric saddle-point systems of the FSI solver.
//!
//! ## Why not LU
//!
//! The FSI step matrix `[A Bᵀ; B −C]` (A symmetric positive definite on the
//! velocities, C symmetric positive semi-definite on the pressures) is
//! symmetric once the prescribed unknowns are eliminated from rows *and*
//! columns. A symmetric factorisation stores one triangle (half of LU's
//! factors), orders by approximate minimum degree on the symmetric pattern
//! (less fill than the column ordering of an unsymmetric LU) and its
//! triangular solves — the dominant per-step cost — touch half the memory.
//!
//! ## Pivots without pivoting
//!
//! LDLᵀ without pivoting exists for any symmetric quasi-definite matrix, but
//! the incompressible-fluid pressure block is zero, so a pressure pivot may
//! be (numerically) zero when it is eliminated before its velocity
//! neighbours. The caller gives the expected sign of every pivot (+1 for a
//! velocity or an identity row, −1 for a pressure); faer's *signed dynamic
//! regularisation* replaces a pivot of the wrong sign or of magnitude below
//! `ε · scale` by `±δ · scale`. The factorisation is then that of a slightly
//! perturbed matrix, so solves are checked against the exact matrix and
//! refined until the normwise backward error is below [`REFINE_TOLERANCE`].
//! The check costs a product with the matrix (about a tenth of a solve at
//! 40k unknowns), so it is made on every solve only until a factorisation
//! has proven itself: the first [`VERIFIED_SOLVES`] solves after each
//! (re)factorisation, then every [`CHECK_INTERVAL`]-th; a check that needs
//! refinement puts the factorisation back on probation. The count of
//! refinement steps is reported.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::{LdltParams, LdltRegularization};
use faer::sparse::SparseColMat;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LdltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::{Conj, MatMut, Par, Side, Spec};

use super::ldlt_sweep::SupernodalSweeps;
use super::solve::SolveError;
use super::sparse::CsrMatrix;

/// Normwise backward error below which a solve is accepted.
pub const REFINE_TOLERANCE: f64 = 1e-14;
/// Refinement steps after which a solve gives up (reported as an error).
pub const MAX_REFINEMENTS: usize = 8;
/// Solves after a (re)factorisation that are always checked.
pub const VERIFIED_SOLVES: usize = 4;
/// After probation, every this many solves is checked.
pub const CHECK_INTERVAL: usize = 16;
/// Pivots below `PIVOT_EPSILON · scale` (or of the wrong sign) are replaced.
const PIVOT_EPSILON: f64 = 1e-13;
/// Replacement magnitude of a regularised pivot, relative to `scale`.
const PIVOT_DELTA: f64 = 1e-9;

/// A symmetric LDLᵀ factorisation whose symbolic part is reused.
pub struct SparseLdlt {
    /// Shared by clones ([`SparseLdlt::clone_factor`]): the ordering and
    /// supernodal structure do not change with the values.
    symbolic: std::sync::Arc<SymbolicCholesky<usize>>,
    factor_values: Vec<f64>,
    signs: Vec<i8>,
    /// Symmetric diagonal scaling `S`: the factorised matrix is `S A S`.
    scaling: Vec<f64>,
    /// The lower triangle of `S A S` handed to faer (pattern kept between
    /// refactorisations, values rewritten).
    lower: SparseColMat<usize, f64>,
    matrix: CsrMatrix,
    /// ‖A‖∞ (largest absolute row sum).
    matrix_norm: f64,
    /// Refinement steps taken by all solves so far.
    refinements: std::cell::Cell<usize>,
    /// Solves since the factorisation was last put on probation.
    solves_since_probation: std::cell::Cell<usize>,
    /// Our own sweeps over faer's supernodal layout (`None`: faer's solve,
    /// for a simplicial factor), with their scratch vectors.
    sweeps: Option<SupernodalSweeps>,
    sweep_scratch: std::cell::RefCell<(Vec<f64>, Vec<f64>)>,
}

impl std::fmt::Debug for SparseLdlt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLdlt")
            .field("n", &self.matrix.nrows)
            .field("factor_nnz", &self.factor_values.len())
            .finish()
    }
}

/// Lower triangle of `S A S` in CSC (`A` symmetric: the upper triangle of
/// the CSR rows, read as columns).
fn scaled_lower_triangle_csc(
    a: &CsrMatrix,
    s: &[f64],
) -> Result<SparseColMat<usize, f64>, SolveError> {
    // For a symmetric matrix, column i of the lower triangle holds the
    // entries j ≥ i of row i, already sorted: no triplet sort needed.
    if a.nrows != a.ncols || s.len() != a.nrows {
        return Err(SolveError::Build(format!(
            "LDLᵀ: {}×{} matrix with {} scaling factors",
            a.nrows,
            a.ncols,
            s.len()
        )));
    }
    let mut col_ptr = Vec::with_capacity(a.nrows + 1);
    let mut row_idx = Vec::with_capacity(a.nnz() / 2 + a.nrows);
    col_ptr.push(0);
    for i in 0..a.nrows {
        row_idx.extend(
            a.col[a.row_ptr[i]..a.row_ptr[i + 1]]
                .iter()
                .filter(|&&j| j >= i),
        );
        col_ptr.push(row_idx.len());
    }
    let values = vec![0.0; row_idx.len()];
    let symbolic =
        faer::sparse::SymbolicSparseColMat::new_checked(a.nrows, a.ncols, col_ptr, None, row_idx);
    let mut lower = SparseColMat::new(symbolic, values);
    fill_scaled_lower(lower.val_mut(), a, s);
    Ok(lower)
}

/// The values of [`scaled_lower_triangle_csc`]'s pattern for `S A S`.
fn fill_scaled_lower(out: &mut [f64], a: &CsrMatrix, s: &[f64]) {
    let mut c = 0;
    for i in 0..a.nrows {
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            let j = a.col[k];
            if j >= i {
                out[c] = s[i] * a.val[k] * s[j];
                c += 1;
            }
        }
    }
}

/// Symmetric scaling that brings the pivots near ±1: `1/√|a_ii|` for the
/// positive (velocity) unknowns; for the negative (pressure) ones the
/// magnitude of their Schur-complement pivot is estimated by
/// `|a_ii| + Σ_j a_ij² / |a_jj|` over the positive neighbours `j`.
fn pivot_scaling(a: &CsrMatrix, signs: &[i8]) -> Vec<f64> {
    let diag: Vec<f64> = (0..a.nrows).map(|i| a.get(i, i).abs()).collect();
    (0..a.nrows)
        .map(|i| {
            let mut d = diag[i];
            if signs[i] < 0 {
                for k in a.row_ptr[i]..a.row_ptr[i + 1] {
                    let j = a.col[k];
                    if j != i && signs[j] > 0 && diag[j] > 0.0 {
                        d += a.val[k] * a.val[k] / diag[j];
                    }
                }
            }
            if d > 0.0 && d.is_finite() {
                1.0 / d.sqrt()
            } else {
                1.0
            }
        })
        .collect()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// ‖A‖∞, the largest absolute row sum.
fn row_sum_norm(a: &CsrMatrix) -> f64 {
    (0..a.nrows)
        .map(|i| {
            (a.row_ptr[i]..a.row_ptr[i + 1])
                .map(|k| a.val[k].abs())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// Largest |diagonal| of `a` (the scale of the regularisation thresholds).
fn diagonal_scale(a: &CsrMatrix) -> f64 {
    let mut s: f64 = 0.0;
    for i in 0..a.nrows {
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            if a.col[k] == i {
                s = s.max(a.val[k].abs());
            }
        }
    }
    if s > 0.0 { s } else { 1.0 }
}

/// Checks that `a` is square and numerically symmetric (relative 1e-12).
fn check_symmetric(a: &CsrMatrix) -> Result<(), SolveError> {
    if a.nrows != a.ncols {
        return Err(SolveError::Build(format!(
            "LDLᵀ needs a square matrix, got {}×{}",
            a.nrows, a.ncols
        )));
    }
    let scale = diagonal_scale(a);
    for i in 0..a.nrows {
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            let j = a.col[k];
            let aji = a.get(j, i);
            if (a.val[k] - aji).abs() > 1e-12 * scale {
                return Err(SolveError::Build(format!(
                    "LDLᵀ needs a symmetric matrix: a[{i},{j}] = {:e} but a[{j},{i}] = {aji:e}",
                    a.val[k]
                )));
            }
        }
    }
    Ok(())
}

impl SparseLdlt {
    /// Symbolic (AMD ordering, supernodal structure) and numeric
    /// factorisation of the symmetric matrix `a`; `signs[i]` is the expected
    /// sign of pivot `i` (+1 or −1).
    pub fn factor(a: &CsrMatrix, signs: Vec<i8>) -> Result<Self, SolveError> {
        check_symmetric(a)?;
        if signs.len() != a.nrows {
            return Err(SolveError::Build(format!(
                "{} pivot signs for {} unknowns",
                signs.len(),
                a.nrows
            )));
        }
        let scaling = pivot_scaling(a, &signs);
        let lower = scaled_lower_triangle_csc(a, &scaling)?;
        let symbolic = factorize_symbolic_cholesky(
            lower.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| SolveError::Symbolic(format!("{e:?}")))?;
        let sweeps = SupernodalSweeps::new(&symbolic);
        let mut this = Self {
            factor_values: vec![0.0; symbolic.len_val()],
            sweeps,
            sweep_scratch: Default::default(),
            symbolic: std::sync::Arc::new(symbolic),
            signs,
            scaling,
            lower,
            matrix_norm: row_sum_norm(a),
            matrix: a.clone(),
            refinements: std::cell::Cell::new(0),
            solves_since_probation: std::cell::Cell::new(0),
        };
        this.numeric()?;
        Ok(this)
    }

    fn numeric(&mut self) -> Result<(), SolveError> {
        let scale = 1.0; // the scaled matrix has pivots of order one
        let params: Spec<LdltParams, f64> = Default::default();
        let par = Par::Seq;
        let mut mem = MemBuffer::try_new(
            self.symbolic
                .factorize_numeric_ldlt_scratch::<f64>(par, params),
        )
        .map_err(|e| SolveError::Numeric(format!("out of memory: {e:?}")))?;
        // without the signed regularisation the porcine matrix meets an
        // exact zero pivot (a fluid pressure eliminated before its velocities)
        let regularization = LdltRegularization {
            dynamic_regularization_signs: Some(&self.signs),
            dynamic_regularization_delta: PIVOT_DELTA * scale,
            dynamic_regularization_epsilon: PIVOT_EPSILON * scale,
        };
        self.factor_values.fill(0.0);
        self.solves_since_probation.set(0);
        self.symbolic
            .factorize_numeric_ldlt::<f64>(
                &mut self.factor_values,
                self.lower.as_ref(),
                Side::Lower,
                regularization,
                par,
                MemStack::new(&mut mem),
                params,
            )
            .map_err(|e| SolveError::Numeric(format!("{e:?}")))?;
        Ok(())
    }

    /// An independent copy of the factorisation (values, matrix and
    /// scaling copied; the symbolic part shared), e.g. for another thread
    /// to refactorise at other values without a second ordering. The copy
    /// starts its own probation.
    pub fn clone_factor(&self) -> Self {
        Self {
            symbolic: std::sync::Arc::clone(&self.symbolic),
            factor_values: self.factor_values.clone(),
            signs: self.signs.clone(),
            scaling: self.scaling.clone(),
            lower: self.lower.clone(),
            matrix: self.matrix.clone(),
            matrix_norm: self.matrix_norm,
            refinements: std::cell::Cell::new(0),
            solves_since_probation: std::cell::Cell::new(0),
            sweeps: self.sweeps.clone(),
            sweep_scratch: std::cell::RefCell::new((Vec::new(), Vec::new())),
        }
    }

    /// Numeric refactorisation of a matrix with the same pattern.
    pub fn refactor(&mut self, a: &CsrMatrix) -> Result<(), SolveError> {
        if a.row_ptr != self.matrix.row_ptr || a.col != self.matrix.col {
            return Err(SolveError::PatternChanged);
        }
        self.refactor_values(&a.val)
    }

    /// Numeric refactorisation with new values on the factorised matrix's
    /// pattern (`values` in its CSR order, see [`SparseLdlt::matrix`]) —
    /// no pattern work at all, for callers that update values in place.
    pub fn refactor_values(&mut self, values: &[f64]) -> Result<(), SolveError> {
        if values.len() != self.matrix.val.len() {
            return Err(SolveError::Build(format!(
                "LDLᵀ refactorisation with {} values for a pattern of {}",
                values.len(),
                self.matrix.val.len()
            )));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::Build(format!(
                "LDLᵀ refactorisation: value {k} is {}",
                values[k]
            )));
        }
        self.matrix.val.copy_from_slice(values);
        self.matrix_norm = row_sum_norm(&self.matrix);
        self.scaling = pivot_scaling(&self.matrix, &self.signs);
        fill_scaled_lower(self.lower.val_mut(), &self.matrix, &self.scaling);
        self.numeric()
    }

    /// The factorised (unscaled) matrix.
    pub fn matrix(&self) -> &CsrMatrix {
        &self.matrix
    }

    /// `b ← A⁻¹ b` through the factors of `S A S`: `x = S (S A S)⁻¹ S b`.
    fn solve_factor(&self, b: &mut [f64]) {
        for (bi, si) in b.iter_mut().zip(&self.scaling) {
            *bi *= si;
        }
        self.solve_scaled(b);
        for (bi, si) in b.iter_mut().zip(&self.scaling) {
            *bi *= si;
        }
    }

    fn solve_scaled(&self, b: &mut [f64]) {
        if let Some(sweeps) = &self.sweeps {
            let mut scratch = self.sweep_scratch.borrow_mut();
            let (x, t) = &mut *scratch;
            sweeps.solve(&self.factor_values, b, x, t);
            return;
        }
        self.solve_scaled_faer(b);
    }

    /// faer's own supernodal/simplicial solve (the reference of the sweeps).
    fn solve_scaled_faer(&self, b: &mut [f64]) {
        let par = Par::Seq;
        let mut mem = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1, par));
        let ldlt = LdltRef::new(&self.symbolic, &self.factor_values);
        let n = b.len();
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(b, n, 1),
            par,
            MemStack::new(&mut mem),
        );
    }

    /// Solves `A x = b` in place (`b` becomes `x`), refining against the
    /// exact matrix until the normwise backward error
    /// `‖b − A x‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` is below [`REFINE_TOLERANCE`].
    pub fn solve_in_place(&self, b: &mut [f64]) -> Result<(), SolveError> {
        let n = self.matrix.nrows;
        if b.len() != n {
            return Err(SolveError::RhsLength {
                got: b.len(),
                expected: n,
            });
        }
        let k = self.solves_since_probation.get();
        self.solves_since_probation.set(k + 1);
        if k >= VERIFIED_SOLVES && !k.is_multiple_of(CHECK_INTERVAL) {
            self.solve_factor(b);
            return if b.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(SolveError::NonFinite)
            };
        }
        let rhs = b.to_vec();
        self.solve_factor(b);
        self.refine(b, &rhs)
    }

    /// Checks `x` (already `≈ A⁻¹ rhs`) against the exact matrix and
    /// refines it until the backward error is below [`REFINE_TOLERANCE`].
    fn refine(&self, b: &mut [f64], rhs: &[f64]) -> Result<(), SolveError> {
        let n = self.matrix.nrows;
        let b_norm = max_abs(rhs);
        if b_norm == 0.0 {
            return if b.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(SolveError::NonFinite)
            };
        }
        let mut r = vec![0.0; n];
        let mut last_error = f64::INFINITY;
        for _ in 0..=MAX_REFINEMENTS {
            self.matrix.mul_vec(b, &mut r);
            for (ri, bi) in r.iter_mut().zip(rhs) {
                *ri = bi - *ri;
            }
            let backward_error = max_abs(&r) / (self.matrix_norm * max_abs(b) + b_norm);
            if !backward_error.is_finite() {
                return Err(SolveError::NonFinite);
            }
            if backward_error <= REFINE_TOLERANCE {
                return Ok(());
            }
            if backward_error > 0.5 * last_error {
                break; // stagnated above the tolerance
            }
            last_error = backward_error;
            self.solves_since_probation.set(0);
            self.solve_factor(&mut r);
            for (xi, di) in b.iter_mut().zip(&r) {
                *xi += di;
            }
            self.refinements.set(self.refinements.get() + 1);
        }
        Err(SolveError::Numeric(format!(
            "LDLᵀ iterative refinement stalled at a backward error of {last_error:e} (tolerance {REFINE_TOLERANCE:e})"
        )))
    }

    /// Two solves `A x = b` in place, as two calls of
    /// [`Self::solve_in_place`] would make them (same checks and
    /// refinement), with one pass over the factor for both right-hand
    /// sides.
    pub fn solve_pair_in_place(&self, b0: &mut [f64], b1: &mut [f64]) -> Result<(), SolveError> {
        let n = self.matrix.nrows;
        let Some(sweeps) = &self.sweeps else {
            self.solve_in_place(b0)?;
            return self.solve_in_place(b1);
        };
        for b in [&*b0, &*b1] {
            if b.len() != n {
                return Err(SolveError::RhsLength {
                    got: b.len(),
                    expected: n,
                });
            }
        }
        let k = self.solves_since_probation.get();
        self.solves_since_probation.set(k + 2);
        let checked = |k: usize| k < VERIFIED_SOLVES || k.is_multiple_of(CHECK_INTERVAL);
        let rhs = [
            checked(k).then(|| b0.to_vec()),
            checked(k + 1).then(|| b1.to_vec()),
        ];
        for b in [&mut *b0, &mut *b1] {
            for (bi, si) in b.iter_mut().zip(&self.scaling) {
                *bi *= si;
            }
        }
        {
            let mut scratch = self.sweep_scratch.borrow_mut();
            let (x, t) = &mut *scratch;
            sweeps.solve_pair(&self.factor_values, b0, b1, x, t);
        }
        for b in [&mut *b0, &mut *b1] {
            for (bi, si) in b.iter_mut().zip(&self.scaling) {
                *bi *= si;
            }
        }
        for (b, rhs) in [(b0, &rhs[0]), (b1, &rhs[1])] {
            match rhs {
                Some(rhs) => self.refine(b, rhs)?,
                None if b.iter().all(|v| v.is_finite()) => {}
                None => return Err(SolveError::NonFinite),
            }
        }
        Ok(())
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.matrix.nrows
    }

    /// Stored entries of the factor L (including the diagonal D).
    pub fn factor_nnz(&self) -> usize {
        self.factor_values.len()
    }

    /// Refinement steps taken by all solves so far.
    pub fn refinements(&self) -> usize {
        self.refinements.get()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::sparse::Triplets;

    fn csr(n: usize, entries: &[(usize, usize, f64)]) -> CsrMatrix {
        let mut t = Triplets::new(n, n);
        for &(i, j, v) in entries {
            t.push(i, j, v);
        }
        CsrMatrix::from_triplets(&t)
    }

    /// A Stokes-like saddle point: SPD velocity block, zero pressure block.
    fn saddle_point() -> CsrMatrix {
        csr(
            5,
            &[
                (0, 0, 4.0),
                (0, 1, -1.0),
                (1, 0, -1.0),
                (1, 1, 4.0),
                (1, 2, -1.0),
                (2, 1, -1.0),
                (2, 2, 4.0),
                (3, 3, 1.0), // an identity (prescribed) row
                (0, 4, 1.0),
                (4, 0, 1.0),
                (2, 4, -1.0),
                (4, 2, -1.0),
            ],
        )
    }

    #[test]
    fn solves_a_saddle_point_with_a_zero_pressure_block_to_round_off() {
        let a = saddle_point();
        let ldlt = SparseLdlt::factor(&a, vec![1, 1, 1, 1, -1]).unwrap();
        let x = [1.0, -2.0, 0.5, 3.0, -0.25];
        let mut b = vec![0.0; 5];
        a.mul_vec(&x, &mut b);
        ldlt.solve_in_place(&mut b).unwrap();
        for (bi, xi) in b.iter().zip(x) {
            assert!((bi - xi).abs() < 1e-13, "{bi} vs {xi}");
        }
        assert!(ldlt.factor_nnz() >= 5);
    }

    #[test]
    fn refactorisation_with_new_values_solves_the_new_matrix() {
        let a = saddle_point();
        let mut ldlt = SparseLdlt::factor(&a, vec![1, 1, 1, 1, -1]).unwrap();
        let mut a2 = a.clone();
        for (k, v) in a2.val.iter_mut().enumerate() {
            if a.col[k] < 3 && *v > 3.0 {
                *v *= 3.0; // stiffer velocity block, same pattern
            }
        }
        ldlt.refactor(&a2).unwrap();
        let x = [0.3, 0.1, -0.7, 1.0, 2.0];
        let mut b = vec![0.0; 5];
        a2.mul_vec(&x, &mut b);
        // more solves than the probation period: the unchecked ones too
        for _ in 0..(VERIFIED_SOLVES + 3) {
            let mut y = b.clone();
            ldlt.solve_in_place(&mut y).unwrap();
            for (yi, xi) in y.iter().zip(x) {
                assert!((yi - xi).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn bad_input_is_refused_with_a_message() {
        let unsym = csr(2, &[(0, 0, 1.0), (0, 1, 2.0), (1, 1, 1.0)]);
        let e = SparseLdlt::factor(&unsym, vec![1, 1]).unwrap_err();
        assert!(e.to_string().contains("symmetric"), "{e}");
        let a = saddle_point();
        let e = SparseLdlt::factor(&a, vec![1; 3]).unwrap_err();
        assert!(e.to_string().contains("3 pivot signs for 5"), "{e}");
        let mut ldlt = SparseLdlt::factor(&a, vec![1, 1, 1, 1, -1]).unwrap();
        assert!(ldlt.solve_in_place(&mut [0.0; 4]).is_err());
        let other = csr(
            5,
            &[
                (0, 0, 1.0),
                (1, 1, 1.0),
                (2, 2, 1.0),
                (3, 3, 1.0),
                (4, 4, -1.0),
            ],
        );
        assert!(matches!(
            ldlt.refactor(&other),
            Err(SolveError::PatternChanged)
        ));
    }

    #[test]
    fn a_singular_system_is_an_error_not_a_wrong_answer() {
        // two identical pressure constraints: the pressure is not unique and
        // B has dependent rows, so no factorisation can satisfy every b
        let a = csr(
            4,
            &[
                (0, 0, 2.0),
                (1, 1, 2.0),
                (0, 2, 1.0),
                (2, 0, 1.0),
                (0, 3, 1.0),
                (3, 0, 1.0),
            ],
        );
        let result = SparseLdlt::factor(&a, vec![1, 1, -1, -1]).and_then(|l| {
            let mut b = vec![0.0, 0.0, 1.0, 2.0]; // inconsistent constraints
            l.solve_in_place(&mut b)
        });
        assert!(result.is_err(), "{result:?}");
    }

    /// A 2D five-point Laplacian on a `k × k` grid (SPD, supernodal in faer).
    fn grid_laplacian(k: usize) -> CsrMatrix {
        let mut e = Vec::new();
        let id = |i: usize, j: usize| i * k + j;
        for i in 0..k {
            for j in 0..k {
                e.push((
                    id(i, j),
                    id(i, j),
                    4.0 + 1e-3 * ((i * 7 + j * 3) % 5) as f64,
                ));
                if i + 1 < k {
                    e.push((id(i, j), id(i + 1, j), -1.0));
                    e.push((id(i + 1, j), id(i, j), -1.0));
                }
                if j + 1 < k {
                    e.push((id(i, j), id(i, j + 1), -1.0));
                    e.push((id(i, j + 1), id(i, j), -1.0));
                }
            }
        }
        csr(k * k, &e)
    }

    #[test]
    fn paired_solves_agree_with_single_solves() {
        let a = grid_laplacian(200);
        let n = a.nrows;
        let ldlt = SparseLdlt::factor(&a, vec![1; n]).unwrap();
        assert!(ldlt.sweeps.is_some(), "faer chose a supernodal factor");
        let b0: Vec<f64> = (0..n)
            .map(|i| ((i * 31 % 97) as f64 - 48.0) / 7.0)
            .collect();
        let b1: Vec<f64> = (0..n)
            .map(|i| ((i * 17 % 53) as f64 - 20.0) / 3.0)
            .collect();
        // through probation (singles inside) and past it (one pass)
        for round in 0..24 {
            let (mut x0, mut x1) = (b0.clone(), b1.clone());
            ldlt.solve_pair_in_place(&mut x0, &mut x1).unwrap();
            let (mut y0, mut y1) = (b0.clone(), b1.clone());
            ldlt.solve_scaled_reference(&mut y0);
            ldlt.solve_scaled_reference(&mut y1);
            for (x, y) in [(&x0, &y0), (&x1, &y1)] {
                let scale = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let diff = x
                    .iter()
                    .zip(y)
                    .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
                assert!(
                    diff <= 1e-12 * scale,
                    "round {round}: {diff:e} of {scale:e}"
                );
            }
        }
        let mut short = vec![0.0; n - 1];
        let mut fine = b0.clone();
        assert!(ldlt.solve_pair_in_place(&mut fine, &mut short).is_err());
    }

    /// `A⁻¹ b` by faer's own solve through the scaling, no refinement.
    impl SparseLdlt {
        fn solve_scaled_reference(&self, b: &mut [f64]) {
            for (bi, si) in b.iter_mut().zip(&self.scaling) {
                *bi *= si;
            }
            self.solve_scaled_faer(b);
            for (bi, si) in b.iter_mut().zip(&self.scaling) {
                *bi *= si;
            }
        }
    }

    #[test]
    fn own_sweeps_agree_with_fairs_solve_on_a_supernodal_factor() {
        let a = grid_laplacian(200);
        let n = a.nrows;
        let ldlt = SparseLdlt::factor(&a, vec![1; n]).unwrap();
        assert!(ldlt.sweeps.is_some(), "faer chose a supernodal factor");
        let b: Vec<f64> = (0..n)
            .map(|i| ((i * 31 % 97) as f64 - 48.0) / 7.0)
            .collect();
        let (mut ours, mut faers) = (b.clone(), b.clone());
        ldlt.solve_scaled(&mut ours);
        ldlt.solve_scaled_faer(&mut faers);
        let scale = faers.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let diff = ours
            .iter()
            .zip(&faers)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(diff <= 1e-13 * scale, "{diff:e} of {scale:e}");
        // and the whole solve is right
        let mut x = b.clone();
        ldlt.solve_in_place(&mut x).unwrap();
        let mut r = vec![0.0; n];
        a.mul_vec(&x, &mut r);
        let res = r
            .iter()
            .zip(&b)
            .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(res < 1e-12, "{res:e}");
    }
}
