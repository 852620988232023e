//! Triplet assembly and a compact CSR matrix (mat-vec for right-hand sides).

use faer::sparse::{SparseColMat, Triplet};

use super::solve::SolveError;

/// Coordinate-format accumulator; duplicates are summed on conversion.
#[derive(Clone, Debug, Default)]
pub struct Triplets {
    pub nrows: usize,
    pub ncols: usize,
    pub entries: Vec<(usize, usize, f64)>,
}

impl Triplets {
    pub fn new(nrows: usize, ncols: usize) -> Self {
        Self {
            nrows,
            ncols,
            entries: Vec::new(),
        }
    }

    /// Adds `v` at `(i, j)` (skips exact zeros).
    #[inline]
    pub fn push(&mut self, i: usize, j: usize, v: f64) {
        if v != 0.0 {
            self.entries.push((i, j, v));
        }
    }
}

/// Compressed sparse row matrix with sorted, unique column indices.
#[derive(Clone, Debug, Default)]
pub struct CsrMatrix {
    pub nrows: usize,
    pub ncols: usize,
    pub row_ptr: Vec<usize>,
    pub col: Vec<usize>,
    pub val: Vec<f64>,
}

impl CsrMatrix {
    /// Builds from triplets, summing duplicates: entries bucketed by row
    /// (a counting pass, order kept), then each row sorted by column and
    /// merged — the assembly's cost was a global sort of all triplets
    /// (≈ 8 % of a reduced porcine run) before.
    pub fn from_triplets(t: &Triplets) -> Self {
        let n = t.nrows;
        let mut start = vec![0usize; n + 1];
        for &(i, _, _) in &t.entries {
            start[i + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut bucket: Vec<(usize, f64)> = vec![(0, 0.0); t.entries.len()];
        let mut fill = start.clone();
        for &(i, j, v) in &t.entries {
            bucket[fill[i]] = (j, v);
            fill[i] += 1;
        }
        let mut row_ptr = vec![0usize; n + 1];
        let mut col = Vec::with_capacity(t.entries.len());
        let mut val: Vec<f64> = Vec::with_capacity(t.entries.len());
        for i in 0..n {
            let row = &mut bucket[start[i]..start[i + 1]];
            row.sort_unstable_by_key(|&(j, _)| j);
            let first = col.len();
            for &(j, v) in row.iter() {
                if col.len() > first && col.last() == Some(&j) {
                    *val.last_mut().expect("nonempty") += v;
                } else {
                    col.push(j);
                    val.push(v);
                }
            }
            row_ptr[i + 1] = col.len();
        }
        Self {
            nrows: t.nrows,
            ncols: t.ncols,
            row_ptr,
            col,
            val,
        }
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.nrows) {
            let mut s = 0.0;
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                s += self.val[k] * x[self.col[k]];
            }
            *yi = s;
        }
    }

    /// `y += a · A x`.
    pub fn mul_vec_add(&self, a: f64, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.nrows) {
            let mut s = 0.0;
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                s += self.val[k] * x[self.col[k]];
            }
            *yi += a * s;
        }
    }

    /// `(A x)_i`: one row of the product.
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        (self.row_ptr[i]..self.row_ptr[i + 1])
            .map(|k| self.val[k] * x[self.col[k]])
            .sum()
    }

    /// Entry `(i, j)` (0 where none is stored; columns are sorted per row).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let row = &self.col[self.row_ptr[i]..self.row_ptr[i + 1]];
        row.binary_search(&j)
            .map_or(0.0, |k| self.val[self.row_ptr[i] + k])
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// Converts to faer's CSC format.
    pub fn to_faer(&self) -> Result<SparseColMat<usize, f64>, SolveError> {
        let mut trip = Vec::with_capacity(self.nnz());
        for i in 0..self.nrows {
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                trip.push(Triplet::new(i, self.col[k], self.val[k]));
            }
        }
        SparseColMat::try_new_from_triplets(self.nrows, self.ncols, &trip)
            .map_err(|e| SolveError::Build(format!("{e:?}")))
    }
}

/// Dot product with four partial sums (lets the compiler vectorise).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_are_summed_and_matvec_matches_dense() {
        let mut t = Triplets::new(3, 3);
        t.push(0, 0, 1.0);
        t.push(0, 0, 2.0);
        t.push(2, 1, -1.0);
        t.push(1, 2, 4.0);
        let a = CsrMatrix::from_triplets(&t);
        assert_eq!(a.nnz(), 3);
        let mut y = [0.0; 3];
        a.mul_vec(&[1.0, 2.0, 3.0], &mut y);
        assert_eq!(y, [3.0, 12.0, -2.0]);
    }
}
