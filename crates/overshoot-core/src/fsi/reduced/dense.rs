//! Dense products of tall basis matrices through faer's matrix
//! multiplication (its AVX2/FMA kernels; nalgebra's `tr_mul` on the same
//! sizes was measured ≈ 7 Gflop/s, the largest cost of the basis build).

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::DMatrix;

fn view(a: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols())
}

/// faer's parallelism for `threads` worker threads (1: sequential).
pub(super) fn par(threads: usize) -> Par {
    if threads > 1 {
        Par::rayon(threads)
    } else {
        Par::Seq
    }
}

/// `aᵀ b`.
pub(super) fn tr_mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    tr_mul_par(a, b, Par::Seq)
}

/// `aᵀ b` on `par`.
pub(super) fn tr_mul_par(a: &DMatrix<f64>, b: &DMatrix<f64>, par: Par) -> DMatrix<f64> {
    assert_eq!(a.nrows(), b.nrows(), "tr_mul: row counts differ");
    let mut out = DMatrix::<f64>::zeros(a.ncols(), b.ncols());
    let (r, c) = out.shape();
    matmul(
        MatMut::from_column_major_slice_mut(out.as_mut_slice(), r, c),
        Accum::Replace,
        view(a).transpose(),
        view(b),
        1.0,
        par,
    );
    out
}

/// `a bᵀ`.
pub(super) fn mul_tr(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    assert_eq!(a.ncols(), b.ncols(), "mul_tr: column counts differ");
    let mut out = DMatrix::<f64>::zeros(a.nrows(), b.nrows());
    let (r, c) = out.shape();
    matmul(
        MatMut::from_column_major_slice_mut(out.as_mut_slice(), r, c),
        Accum::Replace,
        view(a),
        view(b).transpose(),
        1.0,
        Par::Seq,
    );
    out
}

/// `a b` on `par`.
pub(super) fn mul(a: &DMatrix<f64>, b: &DMatrix<f64>, par: Par) -> DMatrix<f64> {
    assert_eq!(a.ncols(), b.nrows(), "mul: inner dimensions differ");
    let mut out = DMatrix::<f64>::zeros(a.nrows(), b.ncols());
    let (r, c) = out.shape();
    matmul(
        MatMut::from_column_major_slice_mut(out.as_mut_slice(), r, c),
        Accum::Replace,
        view(a),
        view(b),
        1.0,
        par,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_agree_with_nalgebra() {
        let a = DMatrix::<f64>::from_fn(37, 5, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let b = DMatrix::<f64>::from_fn(37, 4, |i, j| ((i * 5 + j) % 7) as f64 * 0.5);
        let c = DMatrix::<f64>::from_fn(5, 3, |i, j| (i as f64) - (j as f64) * 0.25);
        assert!((tr_mul(&a, &b) - a.tr_mul(&b)).abs().max() < 1e-12);
        assert!((mul(&a, &c, Par::Seq) - &a * &c).abs().max() < 1e-12);
        assert!((mul(&a, &c, par(2)) - &a * &c).abs().max() < 1e-12);
        assert!((tr_mul_par(&a, &b, par(2)) - a.tr_mul(&b)).abs().max() < 1e-12);
        assert!((mul_tr(&a, &a) - &a * a.transpose()).abs().max() < 1e-12);
    }
}
