//! Sparse direct solves with faer 0.24: LU with partial pivoting on the
//! (symmetric indefinite) saddle-point systems of the FSI solver.
//!
//! The symbolic factorisation (fill-reducing ordering, elimination
//! structure) depends only on the sparsity pattern and is kept; when a
//! matrix with the same pattern but new values arrives (a new damping
//! level), only the numeric factorisation is redone.

use faer::linalg::solvers::Solve;
use faer::sparse::SparseColMat;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::{ColMut, Par};

use super::sparse::CsrMatrix;

/// Which sparse direct factorisation a solver uses (a scene setting).
pub use crate::scene::LinearSolverKind;

/// Failures of the sparse direct solver.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error("could not build the sparse matrix: {0}")]
    Build(String),
    #[error("symbolic LU factorisation failed: {0}")]
    Symbolic(String),
    #[error("numeric LU factorisation failed (singular system?): {0}")]
    Numeric(String),
    #[error("new matrix has a different sparsity pattern than the factorised one")]
    PatternChanged,
    #[error("right-hand side has length {got}, system has {expected} unknowns")]
    RhsLength { got: usize, expected: usize },
    #[error("solution contains NaN or infinity")]
    NonFinite,
}

/// A sparse LU factorisation whose symbolic part is reused.
pub struct SparseLu {
    symbolic: SymbolicLu<usize>,
    lu: Lu<usize, f64>,
    pattern: (Vec<usize>, Vec<usize>),
    n: usize,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu").field("n", &self.n).finish()
    }
}

fn pattern_of(a: &CsrMatrix) -> (Vec<usize>, Vec<usize>) {
    (a.row_ptr.clone(), a.col.clone())
}

impl SparseLu {
    /// Symbolic + numeric factorisation of `a` (sequential: one solver per thread).
    pub fn factor(a: &CsrMatrix) -> Result<Self, SolveError> {
        faer::set_global_parallelism(Par::Seq);
        let csc: SparseColMat<usize, f64> = a.to_faer()?;
        let symbolic = SymbolicLu::try_new(csc.symbolic())
            .map_err(|e| SolveError::Symbolic(format!("{e:?}")))?;
        let lu = Lu::try_new_with_symbolic(symbolic.clone(), csc.as_ref())
            .map_err(|e| SolveError::Numeric(format!("{e:?}")))?;
        Ok(Self {
            symbolic,
            lu,
            pattern: pattern_of(a),
            n: a.nrows,
        })
    }

    /// Numeric refactorisation of a matrix with the same pattern.
    pub fn refactor(&mut self, a: &CsrMatrix) -> Result<(), SolveError> {
        if a.row_ptr != self.pattern.0 || a.col != self.pattern.1 {
            return Err(SolveError::PatternChanged);
        }
        let csc = a.to_faer()?;
        self.lu = Lu::try_new_with_symbolic(self.symbolic.clone(), csc.as_ref())
            .map_err(|e| SolveError::Numeric(format!("{e:?}")))?;
        Ok(())
    }

    /// Solves `A x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) -> Result<(), SolveError> {
        if b.len() != self.n {
            return Err(SolveError::RhsLength {
                got: b.len(),
                expected: self.n,
            });
        }
        self.lu.solve_in_place(ColMut::from_slice_mut(b));
        if b.iter().any(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite);
        }
        Ok(())
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::sparse::Triplets;

    #[test]
    fn solves_a_saddle_point_system_and_refactors() {
        // [2 1 1; 1 3 0; 1 0 0] x = b  (indefinite, zero diagonal)
        let mut t = Triplets::new(3, 3);
        for (i, j, v) in [
            (0, 0, 2.0),
            (0, 1, 1.0),
            (1, 0, 1.0),
            (1, 1, 3.0),
            (0, 2, 1.0),
            (2, 0, 1.0),
        ] {
            t.push(i, j, v);
        }
        let a = CsrMatrix::from_triplets(&t);
        let mut lu = SparseLu::factor(&a).unwrap();
        let x = [1.0, -2.0, 0.5];
        let mut b = vec![0.0; 3];
        a.mul_vec(&x, &mut b);
        lu.solve_in_place(&mut b).unwrap();
        for (bi, xi) in b.iter().zip(x) {
            assert!((bi - xi).abs() < 1e-12);
        }
        let mut a2 = a.clone();
        for v in &mut a2.val {
            *v *= 2.0;
        }
        lu.refactor(&a2).unwrap();
        let mut b = vec![0.0; 3];
        a2.mul_vec(&x, &mut b);
        lu.solve_in_place(&mut b).unwrap();
        assert!((b[1] + 2.0).abs() < 1e-12);
        assert!(lu.solve_in_place(&mut [0.0; 2]).is_err());
    }
}
