//! The reduced basis: rational-Krylov sequences of the step matrix, then
//! one M-orthonormal basis of their union (see [`super`] for the method).

use nalgebra::DMatrix;

use crate::fem::SolveError;
/// Dot product, four partial sums (vectorises: the Arnoldi
/// orthogonalisation was ≈ 10 % of a reduced porcine build with a plain
/// iterator sum).
pub(super) use crate::fem::sparse::dot;

use super::super::error::FsiError;
use super::super::operators::Operators;
use super::super::step_solver::StepSolver;
use super::dense;
use super::error::ReducedError;

/// `out = M v` for a velocity-layout vector (`[x (n_v), y (n_v)]`, the
/// scalar ρ-mass applied per component).
pub(super) fn mass_apply(ops: &Operators, v: &[f64], out: &mut [f64]) {
    let n_v = ops.n_v;
    for c in 0..2 {
        ops.mass
            .mul_vec(&v[c * n_v..(c + 1) * n_v], &mut out[c * n_v..(c + 1) * n_v]);
    }
}

/// The Coriolis force per unit ω of a velocity from its mass product
/// `mv = M v`: `G v = 2(M v_y, −M v_x)`, with the fixed rows zeroed.
fn coriolis_from_mass(ops: &Operators, mv: &[f64]) -> Vec<f64> {
    let n_v = ops.n_v;
    let mut g = vec![0.0; 2 * n_v];
    for i in 0..n_v {
        g[i] = 2.0 * mv[n_v + i];
        g[n_v + i] = -2.0 * mv[i];
    }
    for (i, gi) in g.iter_mut().enumerate() {
        if ops.dirichlet.is_fixed[i] {
            *gi = 0.0;
        }
    }
    g
}

/// The step system's right-hand side for a momentum `momentum` (fixed
/// rows forced to 0) and solid-constraint rows `solid_constraint` (fluid
/// constraint rows 0: the velocity comes out discretely divergence-free
/// there).
fn velocity_rhs(ops: &Operators, momentum: &[f64], solid_constraint: Option<&[f64]>) -> Vec<f64> {
    let n2 = 2 * ops.n_v;
    let mut x = vec![0.0; ops.n()];
    for i in 0..n2 {
        if !ops.dirichlet.is_fixed[i] {
            x[i] = momentum[i];
        }
    }
    if let Some(c) = solid_constraint {
        for k in 0..ops.n_p {
            if ops.p_solid[k] {
                x[n2 + k] = c[k];
            }
        }
    }
    if let Some(k) = ops.pinned {
        x[k] = 0.0;
    }
    x
}

/// The velocity part of a solved step system (fixed rows 0).
fn velocity_of(ops: &Operators, mut x: Vec<f64>) -> Result<Vec<f64>, FsiError> {
    if x.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite.into());
    }
    let n2 = 2 * ops.n_v;
    x.truncate(n2);
    for i in 0..n2 {
        if ops.dirichlet.is_fixed[i] {
            x[i] = 0.0;
        }
    }
    Ok(x)
}

/// Solves the step systems `rhs` (each from [`velocity_rhs`]) in pairs —
/// one pass over the factor for two right-hand sides — and returns their
/// velocity parts.
fn solve_velocities(
    ops: &Operators,
    lu: &StepSolver,
    mut rhs: Vec<Vec<f64>>,
) -> Result<Vec<Vec<f64>>, FsiError> {
    for pair in rhs.chunks_mut(2) {
        match pair {
            [a, b] => lu.solve_pair_in_place(a, b)?,
            [a] => lu.solve_in_place(a)?,
            _ => unreachable!("chunks of at most two"),
        }
    }
    rhs.into_iter().map(|x| velocity_of(ops, x)).collect()
}

/// One Arnoldi sequence of [`krylov_velocities`]: its orthonormal states
/// `(s₀u, v)` and the candidate for the next one.
struct Sequence {
    states: Vec<(Vec<f64>, Vec<f64>)>,
    next: Option<(Vec<f64>, Vec<f64>)>,
}

impl Sequence {
    /// Orthogonalises the candidate against the states (one modified
    /// Gram–Schmidt pass, as GMRES does: the sequence only has to generate
    /// the subspace — [`m_orthonormal`] makes the basis orthonormal — and a
    /// second pass changed the porcine history by < 0.01 % at twice the
    /// cost) and keeps it, unless it has (almost) nothing new; `false` when
    /// the sequence has ended.
    fn accept_next(&mut self) -> bool {
        let Some(mut next) = self.next.take() else {
            return false;
        };
        let norm0 = state_norm(&next);
        if !(norm0 > 0.0) {
            return false;
        }
        for (su, v) in &self.states {
            let c = dot(su, &next.0) + dot(v, &next.1);
            axpy(-c, su, &mut next.0);
            axpy(-c, v, &mut next.1);
        }
        let norm = state_norm(&next);
        // an (almost) invariant subspace: nothing new to add
        if !(norm > 1e-10 * norm0) {
            return false;
        }
        scale(1.0 / norm, &mut next.0);
        scale(1.0 / norm, &mut next.1);
        self.states.push(next);
        true
    }
}

/// Velocity parts of Arnoldi sequences of `len` states of the first-order
/// operator `T = (s₀E − 𝒜)⁻¹E` with `s₀ = 1/(θΔt)`, one sequence started
/// from each load of `loads` (`x₀ = (s₀E − 𝒜)⁻¹(0, f)`), using the step
/// matrix `lu` factorised for `(Δt, θ)` at the damping level of interest.
/// The sequences advance in lockstep so that their solves go in pairs
/// through the factor.
///
/// State `x = (u, v)`; one application solves
/// `S v′ = θ(M v − K w)`, `w = θΔt u`, with the solid constraint rows
/// `B_s w/(θ²Δt)` (so the mixed pressure condenses `K + K_vol`), and sets
/// `u′ = θΔt (u + v′)`. The Arnoldi inner product is Euclidean on
/// `(s₀u, v)`, which puts both halves on one scale. Returns one list of
/// velocities per load.
pub(super) fn krylov_velocities(
    ops: &Operators,
    lu: &StepSolver,
    dt_s: f64,
    theta: f64,
    loads: &[&[f64]],
    len: usize,
    coriolis_omega: f64,
) -> Result<Vec<Vec<Vec<f64>>>, FsiError> {
    let n2 = 2 * ops.n_v;
    let th_dt = theta * dt_s;
    let starts = solve_velocities(
        ops,
        lu,
        loads.iter().map(|f| velocity_rhs(ops, f, None)).collect(),
    )?;
    let mut sequences: Vec<Sequence> = starts
        .into_iter()
        .map(|v| {
            let v0: Vec<f64> = v.into_iter().map(|x| theta * x).collect();
            // s₀u₀ = s₀θΔt v₀ = v₀
            Sequence {
                states: Vec::with_capacity(len),
                next: Some((v0.clone(), v0)),
            }
        })
        .collect();
    let mut mv = vec![0.0; n2];
    let mut kw = vec![0.0; n2];
    let mut bw = vec![0.0; ops.n_p];
    loop {
        let mut active = Vec::new();
        let mut rhs = Vec::new();
        for (q, seq) in sequences.iter_mut().enumerate() {
            if seq.states.len() >= len || !seq.accept_next() {
                continue;
            }
            // a sequence just filled needs no further solve
            if seq.states.len() >= len {
                continue;
            }
            let (su, v) = seq.states.last().expect("just accepted");
            // w = θΔt u = θΔt (s₀u)/s₀ = θ²Δt² (s₀u)
            let w: Vec<f64> = su.iter().map(|x| th_dt * th_dt * x).collect();
            mass_apply(ops, v, &mut mv);
            ops.stiff.mul_vec(&w, &mut kw);
            let mut momentum: Vec<f64> = mv.iter().zip(&kw).map(|(m, k)| m - k).collect();
            // Coriolis at ω̂: the shifted operator has −ω̂G beside S/θ, i.e.
            // `(S/θ) v′ = … + ω̂ G v′`; with v′ ≈ v/s₀ lagged to the current
            // vector (one solve instead of a fixed point: ω̂/s₀ ≈ 0.03 on the
            // porcine run, and a subspace generator needs no more)
            if coriolis_omega != 0.0 {
                let g = coriolis_from_mass(ops, &mv);
                let c = coriolis_omega * th_dt;
                for (m, gi) in momentum.iter_mut().zip(&g) {
                    *m += c * gi;
                }
            }
            ops.div.mul_vec(&w, &mut bw);
            let constraint: Vec<f64> = bw.iter().map(|b| b / (theta * th_dt)).collect();
            rhs.push(velocity_rhs(ops, &momentum, Some(&constraint)));
            active.push(q);
        }
        if active.is_empty() {
            break;
        }
        let solved = solve_velocities(ops, lu, rhs)?;
        for (&q, v1) in active.iter().zip(solved) {
            let seq = &mut sequences[q];
            let v1: Vec<f64> = v1.into_iter().map(|x| theta * x).collect();
            let (su, _) = seq.states.last().expect("accepted above");
            // s₀u′ = s₀θΔt(u + v′) = s₀u + v′
            let su1: Vec<f64> = su.iter().zip(&v1).map(|(a, b)| a + b).collect();
            seq.next = Some((su1, v1));
        }
    }
    Ok(sequences
        .into_iter()
        .map(|seq| seq.states.into_iter().map(|(_, v)| v).collect())
        .collect())
}

/// An M-orthonormal basis of the span of `vectors` (columns of the
/// result), dropping directions whose singular value is below
/// `rel_tol` of the largest (after scaling every vector to unit M-norm):
/// eigen-decomposition of the Gram matrix, then one Cholesky pass that
/// restores orthonormality to round-off; the tall products on `threads`
/// threads. Returns `(V, M V)`.
pub(super) fn m_orthonormal(
    ops: &Operators,
    vectors: Vec<Vec<f64>>,
    rel_tol: f64,
    threads: usize,
) -> Result<(DMatrix<f64>, DMatrix<f64>), FsiError> {
    let par = dense::par(threads);
    let n2 = 2 * ops.n_v;
    let m = vectors.len();
    let mut x = DMatrix::<f64>::zeros(n2, m);
    let mut tmp = vec![0.0; n2];
    // each vector is dropped once copied (memory: the paper preset's 144
    // vectors are 230 MB)
    for (j, v) in vectors.into_iter().enumerate() {
        mass_apply(ops, &v, &mut tmp);
        let norm = dot(&v, &tmp).sqrt();
        if !(norm > 0.0) {
            continue;
        }
        for (xi, vi) in x.column_mut(j).iter_mut().zip(&v) {
            *xi = vi / norm;
        }
    }
    // the Gram matrix xᵀ M x by blocks of columns of M x (memory: one
    // block beside x, not a second tall matrix)
    let gram = gram_by_blocks(ops, &x, par);
    let (eigenvalues, eigenvectors) =
        dense::symmetric_eigen(&gram).ok_or(ReducedError::EigenNotConverged {
            what: "Krylov vectors' Gram matrix",
        })?;
    let lmax = eigenvalues.iter().fold(0.0f64, |a, &b| a.max(b));
    let keep: Vec<usize> = (0..m)
        .filter(|&k| eigenvalues[k] > rel_tol * rel_tol * lmax)
        .collect();
    if keep.is_empty() {
        return Err(ReducedError::NothingMoves.into());
    }
    let mut t = DMatrix::<f64>::zeros(m, keep.len());
    for (c, &k) in keep.iter().enumerate() {
        let s = 1.0 / eigenvalues[k].sqrt();
        for r in 0..m {
            t[(r, c)] = eigenvectors[(r, k)] * s;
        }
    }
    let v = dense::mul_in_place(x, &t, par);
    let mv = mass_columns(ops, &v, 0..v.ncols());
    // second pass: V ← V L⁻ᵀ with L Lᵀ = Vᵀ M V
    let gram2 =
        dense::symmetric_tr_mul_by_blocks(&v, &mut |cols| mv.columns_range(cols).into_owned(), par);
    drop(mv);
    let chol = gram2.cholesky().ok_or(ReducedError::BasisRankLost)?;
    let l_inv = chol
        .l()
        .solve_lower_triangular(&DMatrix::identity(keep.len(), keep.len()))
        .ok_or(ReducedError::SingularBasisFactor)?;
    let r_inv = l_inv.transpose();
    let v = dense::mul_in_place(v, &r_inv, par);
    let mv = mass_columns(ops, &v, 0..v.ncols());
    Ok((v, mv))
}

/// `xᵀ M x`, `M x` formed a block of columns at a time (memory: one
/// block beside x, not a second tall matrix; half the flops of the whole
/// product, [`dense::symmetric_tr_mul_by_blocks`]).
fn gram_by_blocks(ops: &Operators, x: &DMatrix<f64>, par: faer::Par) -> DMatrix<f64> {
    dense::symmetric_tr_mul_by_blocks(x, &mut |cols| mass_columns(ops, x, cols), par)
}

/// `M v[:, cols]`, column by column.
fn mass_columns(ops: &Operators, v: &DMatrix<f64>, cols: std::ops::Range<usize>) -> DMatrix<f64> {
    let n2 = v.nrows();
    let mut mv = DMatrix::<f64>::zeros(n2, cols.len());
    for (c, j) in cols.enumerate() {
        mass_apply(
            ops,
            &v.as_slice()[j * n2..(j + 1) * n2],
            &mut mv.as_mut_slice()[c * n2..(c + 1) * n2],
        );
    }
    mv
}

fn state_norm(s: &(Vec<f64>, Vec<f64>)) -> f64 {
    (dot(&s.0, &s.0) + dot(&s.1, &s.1)).sqrt()
}

fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

fn scale(a: f64, x: &mut [f64]) {
    for xi in x {
        *xi *= a;
    }
}
