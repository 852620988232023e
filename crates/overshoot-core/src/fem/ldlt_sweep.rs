//! The triangular sweeps of a supernodal LDLᵀ factor for one right-hand
//! side — the per-step cost of the FSI solver — and for a pair of them
//! ([`SupernodalSweeps::solve_pair`], one pass over the factor).
//!
//! faer stores each supernode `s` (columns `c0..c1`, width `w`) as a dense
//! column-major block of `w + m` rows: the unit lower triangle of the
//! diagonal block (its diagonal holding `D`) on top, then the `m` rows of
//! the supernode's off-diagonal pattern. Its generic solve calls a
//! triangular solve and a matrix product per supernode, which for the
//! small supernodes of a 2D mesh spends more time dispatching than
//! streaming the factor. These sweeps walk the same layout with plain
//! loops:
//!
//! ```text
//! forward:   x_top ← L_top⁻¹ x_top;   t = L_bot x_top;   x[pattern] −= t
//! diagonal:  x ← D⁻¹ x
//! backward:  t = x[pattern];   x_top −= L_botᵀ t;   x_top ← L_top⁻ᵀ x_top
//! ```
//!
//! with the fill-reducing permutation applied before and after, exactly
//! the operations of faer's `SupernodalLdltRef::solve_in_place_with_conj`
//! (so results agree to rounding; a test in `fem::ldlt` checks it).

use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};

use super::sparse::dot;

/// The supernodal layout of a factor, copied out of faer's symbolic part.
#[derive(Clone, Debug)]
pub struct SupernodalSweeps {
    /// First column of each supernode, and past-the-end (`n_s + 1`).
    starts: Vec<usize>,
    /// Offset of each supernode's block in the values (`n_s + 1`).
    value_ptr: Vec<usize>,
    /// Offset of each supernode's off-diagonal pattern in `pattern` (`n_s + 1`).
    pattern_ptr: Vec<usize>,
    pattern: Vec<u32>,
    /// `x_perm[i] = b[perm_fwd[i]]`, `b[i] = x_perm[perm_inv[i]]`.
    perm_fwd: Vec<usize>,
    perm_inv: Vec<usize>,
    /// Length of the longest off-diagonal pattern (size of the scratch).
    max_pattern: usize,
}

impl SupernodalSweeps {
    /// `None` when faer chose a simplicial factor (then its own solve is used).
    pub fn new(symbolic: &SymbolicCholesky<usize>) -> Option<Self> {
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            return None;
        };
        let n = sn.nrows();
        if n >= u32::MAX as usize {
            return None; // row indices are kept as u32
        }
        let n_s = sn.n_supernodes();
        let begin = sn.supernode_begin();
        let end = sn.supernode_end();
        let mut starts: Vec<usize> = begin.to_vec();
        starts.push(if n_s > 0 { end[n_s - 1] } else { 0 });
        let value_ptr: Vec<usize> = sn.col_ptr_for_val()[..=n_s].to_vec();
        let row_ptr = sn.col_ptr_for_row_idx();
        let rows = sn.row_idx();
        let mut pattern_ptr = Vec::with_capacity(n_s + 1);
        let mut pattern = Vec::new();
        let mut max_pattern = 0;
        pattern_ptr.push(0);
        for s in 0..n_s {
            let w = end[s] - begin[s];
            let block = value_ptr[s + 1] - value_ptr[s];
            let m = block.checked_div(w).map_or(0, |rows| rows - w);
            pattern.extend(rows[row_ptr[s]..row_ptr[s] + m].iter().map(|&r| r as u32));
            pattern_ptr.push(pattern.len());
            max_pattern = max_pattern.max(m);
        }
        let (perm_fwd, perm_inv) = match symbolic.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..n).collect(), (0..n).collect()),
        };
        Some(Self {
            starts,
            value_ptr,
            pattern_ptr,
            pattern,
            perm_fwd,
            perm_inv,
            max_pattern,
        })
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.perm_fwd.len()
    }

    /// `b ← A⁻¹ b` for the factor `values` (faer's layout for this
    /// symbolic part); `x` and `t` are scratch, resized as needed.
    pub fn solve(&self, values: &[f64], b: &mut [f64], x: &mut Vec<f64>, t: &mut Vec<f64>) {
        let n = self.n();
        x.resize(n, 0.0);
        t.resize(self.max_pattern, 0.0);
        for (xi, &f) in x.iter_mut().zip(&self.perm_fwd) {
            *xi = b[f];
        }
        let n_s = self.starts.len() - 1;
        for s in 0..n_s {
            self.forward(s, values, x, t);
        }
        for s in 0..n_s {
            let (c0, w, nr, v0) = self.block(s);
            for j in 0..w {
                x[c0 + j] /= values[v0 + j + j * nr];
            }
        }
        for s in (0..n_s).rev() {
            self.backward(s, values, x, t);
        }
        for (bi, &p) in b.iter_mut().zip(&self.perm_inv) {
            *bi = x[p];
        }
    }

    /// `b0 ← A⁻¹ b0` and `b1 ← A⁻¹ b1` in one pass over the factor: the
    /// two right-hand sides are interleaved (`x[2i]`, `x[2i + 1]`), so
    /// every factor entry read serves both. The sweeps stream the factor
    /// from memory, so two solves cost little more than one (measured in
    /// `fsi::reduced`, which runs its Krylov sequences in pairs). The
    /// operations per right-hand side are those of [`Self::solve`] with the
    /// sums grouped differently (results agree to rounding; a test checks
    /// it).
    pub fn solve_pair(
        &self,
        values: &[f64],
        b0: &mut [f64],
        b1: &mut [f64],
        x: &mut Vec<f64>,
        t: &mut Vec<f64>,
    ) {
        let n = self.n();
        x.resize(2 * n, 0.0);
        t.resize(2 * self.max_pattern, 0.0);
        for (i, &f) in self.perm_fwd.iter().enumerate() {
            x[2 * i] = b0[f];
            x[2 * i + 1] = b1[f];
        }
        let n_s = self.starts.len() - 1;
        for s in 0..n_s {
            self.forward_pair(s, values, x, t);
        }
        for s in 0..n_s {
            let (c0, w, nr, v0) = self.block(s);
            for j in 0..w {
                let d = values[v0 + j + j * nr];
                x[2 * (c0 + j)] /= d;
                x[2 * (c0 + j) + 1] /= d;
            }
        }
        for s in (0..n_s).rev() {
            self.backward_pair(s, values, x, t);
        }
        for (i, &p) in self.perm_inv.iter().enumerate() {
            b0[i] = x[2 * p];
            b1[i] = x[2 * p + 1];
        }
    }

    fn forward_pair(&self, s: usize, values: &[f64], x: &mut [f64], t: &mut [f64]) {
        let (c0, w, nr, v0) = self.block(s);
        let pattern = &self.pattern[self.pattern_ptr[s]..self.pattern_ptr[s + 1]];
        let m = pattern.len();
        let x_top = &mut x[2 * c0..2 * (c0 + w)];
        for j in 0..w {
            let (xj0, xj1) = (x_top[2 * j], x_top[2 * j + 1]);
            let col = &values[v0 + j * nr + j + 1..v0 + j * nr + w];
            for (xi, l) in x_top[2 * (j + 1)..].chunks_exact_mut(2).zip(col) {
                xi[0] -= l * xj0;
                xi[1] -= l * xj1;
            }
        }
        if m == 0 {
            return;
        }
        let t = &mut t[..2 * m];
        t.fill(0.0);
        let mut j = 0;
        while j + 2 <= w {
            let at = |k: usize| &values[v0 + (j + k) * nr + w..v0 + (j + k + 1) * nr];
            let (l0, l1) = (at(0), at(1));
            let i0 = 2 * (c0 + j);
            let (a0, a1, b0, b1) = (x[i0], x[i0 + 1], x[i0 + 2], x[i0 + 3]);
            for ((ti, a), b) in t.chunks_exact_mut(2).zip(l0).zip(l1) {
                ti[0] += a * a0 + b * b0;
                ti[1] += a * a1 + b * b1;
            }
            j += 2;
        }
        for j in j..w {
            let (xj0, xj1) = (x[2 * (c0 + j)], x[2 * (c0 + j) + 1]);
            let col = &values[v0 + j * nr + w..v0 + (j + 1) * nr];
            for (ti, l) in t.chunks_exact_mut(2).zip(col) {
                ti[0] += l * xj0;
                ti[1] += l * xj1;
            }
        }
        for (&r, ti) in pattern.iter().zip(t.chunks_exact(2)) {
            let r = r as usize;
            x[2 * r] -= ti[0];
            x[2 * r + 1] -= ti[1];
        }
    }

    fn backward_pair(&self, s: usize, values: &[f64], x: &mut [f64], t: &mut [f64]) {
        let (c0, w, nr, v0) = self.block(s);
        let pattern = &self.pattern[self.pattern_ptr[s]..self.pattern_ptr[s + 1]];
        let m = pattern.len();
        if m > 0 {
            let t = &mut t[..2 * m];
            for (ti, &r) in t.chunks_exact_mut(2).zip(pattern) {
                let r = r as usize;
                ti[0] = x[2 * r];
                ti[1] = x[2 * r + 1];
            }
            for j in 0..w {
                let col = &values[v0 + j * nr + w..v0 + (j + 1) * nr];
                let d = dot_pair(col, t);
                x[2 * (c0 + j)] -= d[0];
                x[2 * (c0 + j) + 1] -= d[1];
            }
        }
        let x_top = &mut x[2 * c0..2 * (c0 + w)];
        for j in (0..w).rev() {
            let col = &values[v0 + j * nr + j + 1..v0 + j * nr + w];
            let d = dot_pair(col, &x_top[2 * (j + 1)..2 * w]);
            x_top[2 * j] -= d[0];
            x_top[2 * j + 1] -= d[1];
        }
    }

    /// `(first column, width, block rows, value offset)` of supernode `s`.
    fn block(&self, s: usize) -> (usize, usize, usize, usize) {
        let c0 = self.starts[s];
        let w = self.starts[s + 1] - c0;
        let m = self.pattern_ptr[s + 1] - self.pattern_ptr[s];
        (c0, w, w + m, self.value_ptr[s])
    }

    fn forward(&self, s: usize, values: &[f64], x: &mut [f64], t: &mut [f64]) {
        let (c0, w, nr, v0) = self.block(s);
        let pattern = &self.pattern[self.pattern_ptr[s]..self.pattern_ptr[s + 1]];
        let m = pattern.len();
        let x_top = &mut x[c0..c0 + w];
        for j in 0..w {
            let xj = x_top[j];
            let col = &values[v0 + j * nr + j + 1..v0 + j * nr + w];
            for (xi, l) in x_top[j + 1..].iter_mut().zip(col) {
                *xi -= l * xj;
            }
        }
        if m == 0 {
            return;
        }
        let t = &mut t[..m];
        t.fill(0.0);
        // four columns per pass over t: a quarter of the traffic on t
        let mut j = 0;
        while j + 4 <= w {
            let at = |k: usize| &values[v0 + (j + k) * nr + w..v0 + (j + k + 1) * nr];
            let (l0, l1, l2, l3) = (at(0), at(1), at(2), at(3));
            let (x0, x1, x2, x3) = (x[c0 + j], x[c0 + j + 1], x[c0 + j + 2], x[c0 + j + 3]);
            for ((((ti, a), b), c), d) in t.iter_mut().zip(l0).zip(l1).zip(l2).zip(l3) {
                *ti += (a * x0 + b * x1) + (c * x2 + d * x3);
            }
            j += 4;
        }
        for j in j..w {
            let xj = x[c0 + j];
            let col = &values[v0 + j * nr + w..v0 + (j + 1) * nr];
            for (ti, l) in t.iter_mut().zip(col) {
                *ti += l * xj;
            }
        }
        for (&r, ti) in pattern.iter().zip(t.iter()) {
            x[r as usize] -= ti;
        }
    }

    fn backward(&self, s: usize, values: &[f64], x: &mut [f64], t: &mut [f64]) {
        let (c0, w, nr, v0) = self.block(s);
        let pattern = &self.pattern[self.pattern_ptr[s]..self.pattern_ptr[s + 1]];
        let m = pattern.len();
        if m > 0 {
            let t = &mut t[..m];
            for (ti, &r) in t.iter_mut().zip(pattern) {
                *ti = x[r as usize];
            }
            let mut j = 0;
            while j + 4 <= w {
                let at = |k: usize| &values[v0 + (j + k) * nr + w..v0 + (j + k + 1) * nr];
                let d = dot4([at(0), at(1), at(2), at(3)], t);
                for k in 0..4 {
                    x[c0 + j + k] -= d[k];
                }
                j += 4;
            }
            for j in j..w {
                let col = &values[v0 + j * nr + w..v0 + (j + 1) * nr];
                x[c0 + j] -= dot(col, t);
            }
        }
        let x_top = &mut x[c0..c0 + w];
        for j in (0..w).rev() {
            let col = &values[v0 + j * nr + j + 1..v0 + j * nr + w];
            x_top[j] -= dot(col, &x_top[j + 1..w]);
        }
    }
}

/// Four dot products with one vector, sharing its loads.
fn dot4(cols: [&[f64]; 4], t: &[f64]) -> [f64; 4] {
    // two partial sums per column: eight independent chains
    let mut acc = [[0.0; 4]; 2];
    let [a, b, c, d] = cols;
    let n = t.len().min(a.len()).min(b.len()).min(c.len()).min(d.len());
    let (t, a, b, c, d) = (&t[..n], &a[..n], &b[..n], &c[..n], &d[..n]);
    let pairs = n / 2;
    for k in 0..pairs {
        for h in 0..2 {
            let i = 2 * k + h;
            let ti = t[i];
            acc[h][0] += a[i] * ti;
            acc[h][1] += b[i] * ti;
            acc[h][2] += c[i] * ti;
            acc[h][3] += d[i] * ti;
        }
    }
    let mut out = [0.0; 4];
    for q in 0..4 {
        out[q] = acc[0][q] + acc[1][q];
    }
    if n % 2 == 1 {
        let i = n - 1;
        out[0] += a[i] * t[i];
        out[1] += b[i] * t[i];
        out[2] += c[i] * t[i];
        out[3] += d[i] * t[i];
    }
    out
}

/// Two dot products of `col` with an interleaved pair `t = [a₀, b₀, a₁,
/// b₁, …]`, two partial sums each.
fn dot_pair(col: &[f64], t: &[f64]) -> [f64; 2] {
    let mut acc = [[0.0; 2]; 2];
    let pairs = t.chunks_exact(2);
    let n = col.len().min(pairs.len());
    let (col, t) = (&col[..n], &t[..2 * n]);
    let mut k = 0;
    while k + 2 <= n {
        for h in 0..2 {
            let l = col[k + h];
            acc[h][0] += l * t[2 * (k + h)];
            acc[h][1] += l * t[2 * (k + h) + 1];
        }
        k += 2;
    }
    let mut out = [acc[0][0] + acc[1][0], acc[0][1] + acc[1][1]];
    if k < n {
        out[0] += col[k] * t[2 * k];
        out[1] += col[k] * t[2 * k + 1];
    }
    out
}
