//! The two dense kernels of the lean reduced step: a matrix–vector
//! product and the two triangular solves of a Cholesky factor, on
//! column-major `r × r` matrices (r ≈ 30–400).
//!
//! Why not nalgebra's `gemv` and `Cholesky::solve_mut`: the crate is built
//! for the x86-64 baseline (SSE2, no FMA), and at these sizes its solve
//! took 2.4× a product (5.4 µs against 2.2 µs at r = 85, measured), a
//! third of a step. Here both loops are written so the compiler
//! vectorises them (contiguous columns, several independent
//! accumulators) and are compiled twice: for AVX2 + FMA, chosen at run
//! time when the processor has them, and for the baseline otherwise.
//! The results agree with nalgebra's to round-off (FMA rounds once per
//! multiply-add), tested.

use nalgebra::{DMatrix, DVector};

/// `y = m x` (`m` column-major, `x` and `y` of the matching lengths).
pub fn matvec(m: &DMatrix<f64>, x: &DVector<f64>, y: &mut DVector<f64>) {
    assert!(
        m.ncols() == x.len() && m.nrows() == y.len(),
        "matvec: shapes"
    );
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the features the function is compiled for are present
        unsafe { matvec_avx2(m.as_slice(), m.nrows(), x.as_slice(), y.as_mut_slice()) };
        return;
    }
    matvec_body(m.as_slice(), m.nrows(), x.as_slice(), y.as_mut_slice());
}

/// Solves `L Lᵀ z = rhs` in place, `l` holding `L` in its lower triangle
/// (the upper one is not read: nalgebra's `Cholesky::l_dirty`).
pub fn cholesky_solve(l: &DMatrix<f64>, rhs: &mut DVector<f64>) {
    assert!(
        l.is_square() && l.nrows() == rhs.len(),
        "cholesky_solve: shapes"
    );
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: as above
        unsafe { cholesky_solve_avx2(l.as_slice(), l.nrows(), rhs.as_mut_slice()) };
        return;
    }
    cholesky_solve_body(l.as_slice(), l.nrows(), rhs.as_mut_slice());
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn matvec_avx2(m: &[f64], rows: usize, x: &[f64], y: &mut [f64]) {
    matvec_body(m, rows, x, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn cholesky_solve_avx2(l: &[f64], n: usize, z: &mut [f64]) {
    cholesky_solve_body(l, n, z)
}

/// `y = Σ_j x_j m[:, j]`, four columns per pass over `y`.
#[inline(always)]
fn matvec_body(m: &[f64], rows: usize, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    let cols = x.len();
    let mut j = 0;
    while j + 4 <= cols {
        let (c0, c1, c2, c3) = (
            &m[j * rows..(j + 1) * rows],
            &m[(j + 1) * rows..(j + 2) * rows],
            &m[(j + 2) * rows..(j + 3) * rows],
            &m[(j + 3) * rows..(j + 4) * rows],
        );
        let (x0, x1, x2, x3) = (x[j], x[j + 1], x[j + 2], x[j + 3]);
        for i in 0..rows {
            y[i] += x0 * c0[i] + x1 * c1[i] + x2 * c2[i] + x3 * c3[i];
        }
        j += 4;
    }
    while j < cols {
        let (c, xj) = (&m[j * rows..(j + 1) * rows], x[j]);
        for i in 0..rows {
            y[i] += xj * c[i];
        }
        j += 1;
    }
}

/// Forward substitution by columns (`L w = z`: axpy on each column below
/// the diagonal), then back substitution by dot products (`Lᵀ z = w`: the
/// column of `L` below the diagonal is the row of `Lᵀ`).
#[inline(always)]
fn cholesky_solve_body(l: &[f64], n: usize, z: &mut [f64]) {
    for j in 0..n {
        let col = &l[j * n..(j + 1) * n];
        let zj = z[j] / col[j];
        z[j] = zj;
        let (below, tail) = (&col[j + 1..], &mut z[j + 1..]);
        for (t, &c) in tail.iter_mut().zip(below) {
            *t -= zj * c;
        }
    }
    for j in (0..n).rev() {
        let col = &l[j * n..(j + 1) * n];
        let dot = dot4(&col[j + 1..], &z[j + 1..]);
        z[j] = (z[j] - dot) / col[j];
    }
}

/// `a · b` with four independent partial sums (vectorisable).
#[inline(always)]
fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (p, q) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += p[k] * q[k];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (p, q) in ra.iter().zip(rb) {
        s += p * q;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> DMatrix<f64> {
        let b = DMatrix::<f64>::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5);
        &b * b.transpose() + DMatrix::identity(n, n) * n as f64
    }

    #[test]
    fn matvec_matches_nalgebra_at_every_remainder() {
        for n in [1, 2, 3, 4, 5, 7, 8, 33, 85] {
            let m = DMatrix::<f64>::from_fn(n + 2, n, |i, j| (i as f64 - 0.3 * j as f64).sin());
            let x = DVector::<f64>::from_fn(n, |i, _| (i as f64 * 0.7).cos());
            let mut y = DVector::zeros(n + 2);
            matvec(&m, &x, &mut y);
            let reference = &m * &x;
            let scale = reference.amax().max(1.0);
            assert!((&y - &reference).amax() <= 1e-13 * scale, "n {n}");
        }
    }

    /// The baseline bodies (what a processor without AVX2 + FMA runs) give
    /// the dispatched results to round-off.
    #[test]
    fn the_baseline_bodies_match_the_dispatched_kernels() {
        let n = 37;
        let m = spd(n);
        let x = DVector::<f64>::from_fn(n, |i, _| (i as f64 * 0.3).sin());
        let (mut y, mut y0) = (DVector::zeros(n), DVector::zeros(n));
        matvec(&m, &x, &mut y);
        matvec_body(m.as_slice(), n, x.as_slice(), y0.as_mut_slice());
        assert!((&y - &y0).amax() <= 1e-12 * y.amax());
        let l = m.clone().cholesky().unwrap().l();
        let (mut z, mut z0) = (x.clone(), x.clone());
        cholesky_solve(&l, &mut z);
        cholesky_solve_body(l.as_slice(), n, z0.as_mut_slice());
        assert!((&z - &z0).amax() <= 1e-12 * z.amax());
    }

    #[test]
    fn cholesky_solve_matches_nalgebra_and_ignores_the_upper_triangle() {
        for n in [1, 2, 5, 8, 31, 85] {
            let a = spd(n);
            let chol = a.clone().cholesky().unwrap();
            let mut l = chol.l_dirty().clone();
            // garbage above the diagonal must not be read
            for j in 1..n {
                for i in 0..j {
                    l[(i, j)] = f64::NAN;
                }
            }
            let rhs = DVector::<f64>::from_fn(n, |i, _| 1.0 + i as f64);
            let mut z = rhs.clone();
            cholesky_solve(&l, &mut z);
            let reference = chol.solve(&rhs);
            assert!(
                (&z - &reference).amax() <= 1e-12 * reference.amax(),
                "n {n}"
            );
            // and it solves the system
            assert!((&a * &z - &rhs).amax() <= 1e-10 * rhs.amax(), "n {n}");
        }
    }
}
