//! Exact discrete incompressibility of the basis vectors in the fluid.
//!
//! Every Krylov vector comes from a step solve whose fluid constraint rows
//! are satisfied only to the solve's accuracy (≈ 10⁻⁸ of `|B||v|` with the
//! regularised LDLᵀ). Orthonormalising nearly dependent vectors divides
//! that leak by the size of each vector's new part, down to the deflation
//! tolerance (10⁻⁷): measured on the toy eye, the basis then leaked up to
//! 34 % of its divergence scale, and since the reduced model has no fluid
//! pressure to resist it, the leaked directions spoiled the run. So each
//! vector is first projected onto the discretely divergence-free space,
//! `v ← v − W⁻¹B_fᵀ (B_f W⁻¹ B_fᵀ)⁻¹ B_f v` with `W = diag(M)` per
//! component and `B_f` the fluid constraint rows the full solver imposes
//! (all but the pinned one), on the free velocity dofs: one small sparse
//! LDLᵀ (fluid pressure unknowns only) factorised once. The correction is
//! of the size of the leak, so the dynamics the vectors carry are kept.

use crate::fem::{CsrMatrix, SparseLdlt, Triplets};

use super::super::error::FsiError;
use super::super::operators::Operators;
use super::error::ReducedError;

/// Projector onto `{v : B_f v = 0}` in the `W` metric.
pub(super) struct DivergenceProjector {
    /// Fluid constraint rows (pressure unknown indices, in `ops.div`).
    rows: Vec<usize>,
    /// `B_f` restricted to the free velocity dofs, one CSR row per entry
    /// of `rows`.
    b_f: CsrMatrix,
    /// `1/W` per velocity dof (0 on fixed dofs).
    w_inv: Vec<f64>,
    schur: Option<SparseLdlt>,
}

impl DivergenceProjector {
    pub(super) fn new(ops: &Operators) -> Result<Self, FsiError> {
        let n_v = ops.n_v;
        let n2 = 2 * n_v;
        let rows: Vec<usize> = (0..ops.n_p)
            .filter(|&q| !ops.p_solid[q] && ops.pinned != Some(n2 + q))
            .collect();
        let mut w_inv = vec![0.0; n2];
        for c in 0..2 {
            for i in 0..n_v {
                let d = ops.mass.get(i, i);
                if !ops.dirichlet.is_fixed[c * n_v + i] && d > 0.0 {
                    w_inv[c * n_v + i] = 1.0 / d;
                }
            }
        }
        let mut t = Triplets::new(rows.len(), n2);
        for (k, &q) in rows.iter().enumerate() {
            for e in ops.div.row_ptr[q]..ops.div.row_ptr[q + 1] {
                let j = ops.div.col[e];
                if w_inv[j] > 0.0 {
                    t.push(k, j, ops.div.val[e]);
                }
            }
        }
        let b_f = CsrMatrix::from_triplets(&t);
        if rows.is_empty() {
            return Ok(Self {
                rows,
                b_f,
                w_inv,
                schur: None,
            });
        }
        // Schur complement B_f W⁻¹ B_fᵀ via the columns of B_f
        let mut by_col: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n2];
        for k in 0..rows.len() {
            for e in b_f.row_ptr[k]..b_f.row_ptr[k + 1] {
                by_col[b_f.col[e]].push((k, b_f.val[e]));
            }
        }
        let mut s = Triplets::new(rows.len(), rows.len());
        for (j, col) in by_col.iter().enumerate() {
            for &(a, va) in col {
                for &(b, vb) in col {
                    s.push(a, b, va * vb * w_inv[j]);
                }
            }
        }
        let schur = SparseLdlt::factor(&CsrMatrix::from_triplets(&s), vec![1; rows.len()])
            .map_err(ReducedError::DivergenceProjector)?;
        Ok(Self {
            rows,
            b_f,
            w_inv,
            schur: Some(schur),
        })
    }

    /// Projects `v` (velocity layout) onto the divergence-free space.
    pub(super) fn project(&self, v: &mut [f64]) -> Result<(), FsiError> {
        let Some(schur) = &self.schur else {
            return Ok(());
        };
        let mut y = vec![0.0; self.rows.len()];
        self.b_f.mul_vec(v, &mut y);
        schur.solve_in_place(&mut y)?;
        self.subtract(v, &y);
        Ok(())
    }

    /// [`Self::project`] on every vector, two at a time through the Schur
    /// factor (one pass over it per pair).
    pub(super) fn project_all(&self, vectors: &mut [Vec<f64>]) -> Result<(), FsiError> {
        let Some(schur) = &self.schur else {
            return Ok(());
        };
        for pair in vectors.chunks_mut(2) {
            match pair {
                [a, b] => {
                    let mut ya = vec![0.0; self.rows.len()];
                    let mut yb = vec![0.0; self.rows.len()];
                    self.b_f.mul_vec(a, &mut ya);
                    self.b_f.mul_vec(b, &mut yb);
                    schur.solve_pair_in_place(&mut ya, &mut yb)?;
                    self.subtract(a, &ya);
                    self.subtract(b, &yb);
                }
                [a] => self.project(a)?,
                _ => unreachable!("chunks of at most two"),
            }
        }
        Ok(())
    }

    /// `v ← v − W⁻¹ B_fᵀ y`.
    fn subtract(&self, v: &mut [f64], y: &[f64]) {
        for k in 0..self.rows.len() {
            for e in self.b_f.row_ptr[k]..self.b_f.row_ptr[k + 1] {
                let j = self.b_f.col[e];
                v[j] -= self.w_inv[j] * self.b_f.val[e] * y[k];
            }
        }
    }
}
