//! Dense products of tall basis matrices through faer's matrix
//! multiplication (its AVX2/FMA kernels; nalgebra's `tr_mul` on the same
//! sizes was measured ≈ 7 Gflop/s, the largest cost of the basis build).

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par, Side};
use nalgebra::{DMatrix, DVector};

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

/// The eigen-decomposition of the symmetric `a` (its lower triangle is
/// read): eigenvalues in nondecreasing order and their orthonormal
/// eigenvectors as columns. faer's blocked tridiagonalisation: 0.12 s
/// against nalgebra's `symmetric_eigen` 0.39 s on a Gram matrix of 896
/// basis vectors (measured side by side, 2026-12-21). `None` if the
/// iteration did not converge.
pub(super) fn symmetric_eigen(a: &DMatrix<f64>) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "symmetric_eigen: not square");
    let evd = view(a).self_adjoint_eigen(Side::Lower).ok()?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let values = DVector::from_fn(n, |i, _| s[i]);
    let vectors = DMatrix::from_fn(n, n, |i, j| u[(i, j)]);
    Some((values, vectors))
}

/// The symmetric `aᵀ b` where `b`'s columns come a block at a time from
/// `block_of_b(columns)` (e.g. `M a` formed per block, never whole): each
/// block is multiplied only by the columns of `a` up to its own (the
/// upper part and the diagonal block), then mirrored with each diagonal
/// block symmetrised — half the flops of the whole product. For `aᵀ b`
/// that is symmetric by construction (a Gram matrix `aᵀ M a`).
pub(super) fn symmetric_tr_mul_by_blocks(
    a: &DMatrix<f64>,
    block_of_b: &mut dyn FnMut(std::ops::Range<usize>) -> DMatrix<f64>,
    par: Par,
) -> DMatrix<f64> {
    const BLOCK: usize = 64;
    let (n, m) = a.shape();
    let mut out = DMatrix::<f64>::zeros(m, m);
    let mut j0 = 0;
    while j0 < m {
        let cols = BLOCK.min(m - j0);
        let b = block_of_b(j0..j0 + cols);
        assert_eq!(
            b.shape(),
            (n, cols),
            "symmetric_tr_mul_by_blocks: block shape"
        );
        let lead = j0 + cols;
        matmul(
            MatMut::from_column_major_slice_with_stride_mut(
                &mut out.as_mut_slice()[j0 * m..],
                lead,
                cols,
                m,
            ),
            Accum::Replace,
            MatRef::from_column_major_slice(&a.as_slice()[..n * lead], n, lead).transpose(),
            view(&b),
            1.0,
            par,
        );
        j0 += cols;
    }
    for j in 0..m {
        for i in 0..j {
            let g = if i / BLOCK == j / BLOCK {
                0.5 * (out[(i, j)] + out[(j, i)])
            } else {
                out[(i, j)]
            };
            out[(i, j)] = g;
            out[(j, i)] = g;
        }
    }
    out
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
#[cfg(test)]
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

/// `out += alpha · a[ra..ra+rows, :]ᵀ b[rb..rb+rows, :]` (row blocks of
/// two column-major matrices with the same row count, as views).
pub(super) fn add_half_tr_mul(
    out: &mut DMatrix<f64>,
    alpha: f64,
    a: &DMatrix<f64>,
    ra: usize,
    b: &DMatrix<f64>,
    rb: usize,
    rows: usize,
) {
    let n = a.nrows();
    assert!(
        b.nrows() == n && ra + rows <= n && rb + rows <= n,
        "add_half_tr_mul: rows"
    );
    assert_eq!(
        out.shape(),
        (a.ncols(), b.ncols()),
        "add_half_tr_mul: output shape"
    );
    let (r, c) = out.shape();
    fn block(m: &DMatrix<f64>, r0: usize, rows: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice_with_stride(&m.as_slice()[r0..], rows, m.ncols(), m.nrows())
    }
    matmul(
        MatMut::from_column_major_slice_mut(out.as_mut_slice(), r, c),
        Accum::Add,
        block(a, ra, rows).transpose(),
        block(b, rb, rows),
        alpha,
        Par::Seq,
    );
}

/// `out += a bᵀ`.
pub(super) fn add_mul_tr(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    assert_eq!(a.ncols(), b.ncols(), "add_mul_tr: column counts differ");
    assert_eq!(
        out.shape(),
        (a.nrows(), b.nrows()),
        "add_mul_tr: output shape"
    );
    let (r, c) = out.shape();
    matmul(
        MatMut::from_column_major_slice_mut(out.as_mut_slice(), r, c),
        Accum::Add,
        view(a),
        view(b).transpose(),
        1.0,
        Par::Seq,
    );
}

/// `a b` on `par` (the reference of [`mul_in_place`]).
#[cfg(test)]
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

/// `x ← x t` in place, keeping the first `t.ncols()` columns of `x`'s
/// storage (`t` is `x.ncols() × k` with `k ≤ x.ncols()`): by blocks of
/// rows, each block's product written back into its own rows of the first
/// k columns, which no later block reads. The trailing columns are freed.
/// Memory: one block of `rows × k` beside `x` instead of a second tall
/// matrix (the basis build's peak: 1.2 → 0.9 GiB on the porcine box).
pub(super) fn mul_in_place(x: DMatrix<f64>, t: &DMatrix<f64>, par: Par) -> DMatrix<f64> {
    let (n, m) = x.shape();
    assert_eq!(m, t.nrows(), "mul_in_place: inner dimensions differ");
    let k = t.ncols();
    assert!(k <= m, "mul_in_place: more columns out than in");
    let mut data: Vec<f64> = x.data.into();
    const BLOCK_ROWS: usize = 4096;
    let mut block = vec![0.0; BLOCK_ROWS.min(n.max(1)) * k];
    let mut r0 = 0;
    while r0 < n {
        let rows = BLOCK_ROWS.min(n - r0);
        let out = &mut block[..rows * k];
        matmul(
            MatMut::from_column_major_slice_mut(out, rows, k),
            Accum::Replace,
            MatRef::from_column_major_slice_with_stride(&data[r0..], rows, m, n),
            view(t),
            1.0,
            par,
        );
        for c in 0..k {
            data[c * n + r0..c * n + r0 + rows].copy_from_slice(&out[c * rows..(c + 1) * rows]);
        }
        r0 += rows;
    }
    data.truncate(n * k);
    data.shrink_to_fit();
    DMatrix::from_vec(n, k, data)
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
        let mut acc = mul_tr(&a, &a);
        add_mul_tr(&mut acc, &a, &a);
        assert!((acc - 2.0 * (&a * a.transpose())).abs().max() < 1e-12);
        // row blocks: rows 3..13 of a against rows 20..30 of b
        let mut half = DMatrix::<f64>::zeros(5, 4);
        add_half_tr_mul(&mut half, -2.0, &a, 3, &b, 20, 10);
        let reference = -2.0 * a.rows(3, 10).transpose() * b.rows(20, 10);
        assert!((half - reference).abs().max() < 1e-12);
    }

    /// faer's eigen-decomposition reconstructs the matrix, in ascending
    /// order, with orthonormal vectors.
    #[test]
    fn the_symmetric_eigen_decomposition_reconstructs_the_matrix() {
        let b = DMatrix::<f64>::from_fn(9, 6, |i, j| (((i * 5 + j * 3) % 7) as f64) - 2.5);
        let a = &b * b.transpose(); // rank 6 of 9: three zero eigenvalues
        let (values, vectors) = symmetric_eigen(&a).unwrap();
        for w in values.as_slice().windows(2) {
            assert!(w[0] <= w[1]);
        }
        let back = &vectors * DMatrix::from_diagonal(&values) * vectors.transpose();
        assert!((back - &a).abs().max() < 1e-10 * a.abs().max());
        let eye = vectors.transpose() * &vectors;
        assert!((eye - DMatrix::<f64>::identity(9, 9)).abs().max() < 1e-12);
    }

    /// The blocked symmetric product equals the plain one, across several
    /// column blocks and a ragged last block.
    #[test]
    fn the_blocked_symmetric_product_equals_the_plain_one() {
        let a = DMatrix::<f64>::from_fn(50, 150, |i, j| (((i * 7 + j * 3) % 11) as f64) - 5.0);
        let weight =
            DMatrix::<f64>::from_fn(
                50,
                50,
                |i, j| if i == j { 1.0 + (i % 3) as f64 } else { 0.0 },
            );
        let wa = &weight * &a;
        let got =
            symmetric_tr_mul_by_blocks(&a, &mut |cols| wa.columns_range(cols).into_owned(), par(2));
        let reference = a.transpose() * &wa;
        assert!((&got - &reference).abs().max() < 1e-9 * reference.abs().max());
        assert_eq!(got, got.transpose());
    }

    /// The in-place product equals the plain one, across several row
    /// blocks, with fewer and with as many columns out as in.
    #[test]
    fn the_in_place_product_equals_the_plain_one() {
        let n = 2 * 4096 + 37;
        let a = DMatrix::<f64>::from_fn(n, 6, |i, j| (((i * 7 + j * 3) % 11) as f64 - 5.0) * 0.1);
        for k in [1, 4, 6] {
            let t = DMatrix::<f64>::from_fn(6, k, |i, j| (i as f64) - (j as f64) * 0.25);
            let reference = &a * &t;
            let got = mul_in_place(a.clone(), &t, par(2));
            assert_eq!(got.shape(), (n, k));
            assert!((got - reference).abs().max() < 1e-12, "k {k}");
        }
    }
}
