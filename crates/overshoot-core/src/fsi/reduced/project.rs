//! Galerkin projection of the finite-element operators onto the reduced
//! basis (see [`super`]): `A_r = VᵀAV`, `D_r`, `K_r = Vᵀ(K + K_vol)V` with
//! the mixed solid pressure condensed, `G_r` (Coriolis) and the two load
//! vectors.

use nalgebra::{DMatrix, DVector};

use crate::fem::CsrMatrix;

use super::super::error::FsiError;
use super::super::operators::Operators;
use super::basis::dot;
use super::dense;
use super::error::ReducedError;

/// The reduced operators (`M_r = I`: the basis is M-orthonormal).
#[derive(Clone)]
pub(super) struct ReducedOperators {
    /// Fluid viscosity `VᵀAV`.
    pub a: DMatrix<f64>,
    /// Unit Kelvin–Voigt operator `VᵀDV`.
    pub d: DMatrix<f64>,
    /// Shear plus condensed volumetric stiffness `Vᵀ(K + B_sᵀP_s⁻¹B_s)V`.
    pub k: DMatrix<f64>,
    /// Coriolis `VᵀGV`, `G v = 2(M v_y, −M v_x)`: the force is `ω G v`.
    pub g: DMatrix<f64>,
    /// Euler load per unit α: `Vᵀ(g_y, −g_x)`.
    pub f_alpha: DVector<f64>,
    /// Centrifugal load per unit ω²: `Vᵀ(g_x, g_y)`.
    pub f_centrifugal: DVector<f64>,
    /// Largest `|B_f φ|_q / Σ_j |B_qj φ_j|` over the fluid constraint rows
    /// and basis vectors: the basis should be divergence-free in the fluid
    /// (round-off; a check).
    pub fluid_divergence_rel: f64,
    /// Solid pressure level of each basis vector as a displacement,
    /// `−P_s⁻¹ B_s V` (n_p × r; 0 on fluid unknowns).
    pub solid_pressure: DMatrix<f64>,
}

/// `acc += (row i of X) V`, from the contiguous rows of V (`vt = Vᵀ`):
/// each stored entry adds one column of `vt` (vectorises).
fn add_row_times_v(x: &CsrMatrix, i: usize, vt: &DMatrix<f64>, acc: &mut [f64]) {
    for e in x.row_ptr[i]..x.row_ptr[i + 1] {
        let (val, src) = (x.val[e], vt.column(x.col[e]));
        for (a, s) in acc.iter_mut().zip(src.as_slice()) {
            *a += val * s;
        }
    }
}

/// `Vᵀ(X V)` for a sparse symmetric `X` over the velocity layout, over
/// the rows where `X` has entries only (the damping lives on the zonules,
/// the stiffness on the solids, the viscosity on the fluid). `vt = Vᵀ`
/// (the rows of `V` contiguous): each stored entry of `X` then adds one
/// contiguous row of `V` of length r (vectorises; the column-by-column
/// gather it replaces was 3 × slower).
fn project_sparse(x: &CsrMatrix, vt: &DMatrix<f64>) -> DMatrix<f64> {
    // rows at a time (memory: the two r × rows blocks of all the solid
    // rows at once were ≈ 250 MB on the porcine box's first stage)
    const BLOCK_ROWS: usize = 2048;
    let r = vt.nrows();
    let rows: Vec<usize> = (0..x.nrows)
        .filter(|&i| x.row_ptr[i + 1] > x.row_ptr[i])
        .collect();
    let mut p = DMatrix::<f64>::zeros(r, r);
    for block in rows.chunks(BLOCK_ROWS) {
        // (X V)ᵀ and Vᵀ on these rows, as r × rows
        let mut xvt = DMatrix::<f64>::zeros(r, block.len());
        let mut vst = DMatrix::<f64>::zeros(r, block.len());
        for (k, &i) in block.iter().enumerate() {
            add_row_times_v(x, i, vt, xvt.column_mut(k).as_mut_slice());
            vst.column_mut(k).copy_from(&vt.column(i));
        }
        dense::add_mul_tr(&mut p, &vst, &xvt);
    }
    0.5 * (&p + p.transpose())
}

/// The stiffness half of the projection: `Vᵀ(K + K_vol)V`, the solid
/// pressure per basis vector and the fluid-divergence check.
pub(super) struct StiffnessPart {
    pub k: DMatrix<f64>,
    pub solid_pressure: DMatrix<f64>,
    pub fluid_divergence_rel: f64,
}

pub(super) fn project_stiffness(
    ops: &Operators,
    vt: &DMatrix<f64>,
) -> Result<StiffnessPart, FsiError> {
    let r = vt.nrows();
    let n_v = ops.n_v;
    let mut k = project_sparse(&ops.stiff, vt);
    // condensed mixed pressure: K_vol = B_sᵀ P_s⁻¹ B_s; B V row by row
    // from the contiguous rows of V (only Vᵀ is needed: the caller may
    // drop V, the build's peak memory)
    let n_p = ops.n_p;
    let mut bvt = DMatrix::<f64>::zeros(r, n_p);
    for q in 0..n_p {
        add_row_times_v(&ops.div, q, vt, bvt.column_mut(q).as_mut_slice());
    }
    let bv = bvt.transpose();
    drop(bvt);
    // |B_f V| against Σ|B_f||V| on the fluid rows the solver imposes
    // (row by row over contiguous rows of V, as `project_sparse`)
    let mut fluid_div = 0.0f64;
    let mut scale = vec![0.0; r];
    for q in 0..n_p {
        if ops.p_solid[q] || ops.pinned == Some(2 * n_v + q) {
            continue;
        }
        scale.fill(0.0);
        for e in ops.div.row_ptr[q]..ops.div.row_ptr[q + 1] {
            let (val, src) = (ops.div.val[e], vt.column(ops.div.col[e]));
            for (a, s) in scale.iter_mut().zip(src.as_slice()) {
                *a += (val * s).abs();
            }
        }
        for (j, &sc) in scale.iter().enumerate() {
            if sc > 0.0 {
                fluid_div = fluid_div.max(bv[(q, j)].abs() / sc);
            }
        }
    }
    // K_vol = (B_s V)ᵀ P_s⁻¹ (B_s V) on the solid unknowns only
    let pressure = PressureMassSolver::new(&ops.pmass, &ops.p_solid)?;
    let n_s = pressure.index.len();
    let mut ys = DMatrix::<f64>::zeros(n_s, r);
    let mut zs = DMatrix::<f64>::zeros(n_s, r);
    for j in 0..r {
        let y: Vec<f64> = pressure.index.iter().map(|&q| bv[(q, j)]).collect();
        let z = pressure.solve(&y)?;
        ys.column_mut(j).copy_from_slice(&y);
        zs.column_mut(j).copy_from_slice(&z);
    }
    let kvol = dense::tr_mul(&ys, &zs);
    k += 0.5 * (&kvol + kvol.transpose());
    let mut solid_pressure = DMatrix::<f64>::zeros(n_p, r);
    for j in 0..r {
        for (k, &q) in pressure.index.iter().enumerate() {
            solid_pressure[(q, j)] = -zs[(k, j)];
        }
    }
    Ok(StiffnessPart {
        k,
        solid_pressure,
        fluid_divergence_rel: fluid_div,
    })
}

/// The other half: viscosity, damping and Coriolis operators.
fn project_fluid_and_damping(
    ops: &Operators,
    v: &DMatrix<f64>,
    vt: &DMatrix<f64>,
    mv: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (n2, r) = v.shape();
    let n_v = ops.n_v;
    let a = project_sparse(&ops.visc, vt);
    let d = project_sparse(&ops.damp, vt);
    // Coriolis from M V: G V = 2(M V_y, −M V_x), so
    // Vᵀ G V = 2 (V_xᵀ (M V)_y − V_yᵀ (M V)_x), on views of the two halves
    // of the rows (no tall G V: 240 MB on the porcine box's first stage)
    assert_eq!(n2, 2 * n_v, "velocity layout");
    let mut g = DMatrix::<f64>::zeros(r, r);
    dense::add_half_tr_mul(&mut g, 2.0, v, 0, mv, n_v, n_v);
    dense::add_half_tr_mul(&mut g, -2.0, v, n_v, mv, 0, n_v);
    (a, d, g)
}

impl ReducedOperators {
    /// Projects the operators of `ops` onto the M-orthonormal `v` (with
    /// `mv = M V`); with `threads > 1` the stiffness half (with its
    /// pressure-mass solves) runs beside the rest.
    pub(super) fn project(
        ops: &Operators,
        v: &DMatrix<f64>,
        mv: &DMatrix<f64>,
        threads: usize,
    ) -> Result<Self, FsiError> {
        let (n2, r) = v.shape();
        let n_v = ops.n_v;
        let vt = v.transpose();
        let vt = &vt;
        let (stiffness, (a, d, g)) = if threads > 1 {
            std::thread::scope(|scope| {
                let stiffness = scope.spawn(|| project_stiffness(ops, vt));
                let rest = project_fluid_and_damping(ops, v, vt, mv);
                let stiffness = stiffness.join().unwrap_or_else(|_| {
                    Err(ReducedError::ThreadPanicked {
                        task: "stiffness projection",
                    }
                    .into())
                });
                (stiffness, rest)
            })
        } else {
            (
                project_stiffness(ops, vt),
                project_fluid_and_damping(ops, v, vt, mv),
            )
        };
        let stiffness = stiffness?;
        let mut fa = vec![0.0; n2];
        let mut fc = vec![0.0; n2];
        for i in 0..n_v {
            fa[i] = ops.gy[i];
            fa[n_v + i] = -ops.gx[i];
            fc[i] = ops.gx[i];
            fc[n_v + i] = ops.gy[i];
        }
        let reduce = |f: &[f64]| DVector::from_fn(r, |j, _| dot(v.column(j).as_slice(), f));
        Ok(Self {
            a,
            d,
            k: stiffness.k,
            g,
            f_alpha: reduce(&fa),
            f_centrifugal: reduce(&fc),
            fluid_divergence_rel: stiffness.fluid_divergence_rel,
            solid_pressure: stiffness.solid_pressure,
        })
    }
}

/// `P_s z = y` on the solid pressure unknowns (`P_s` the pressure mass
/// weighted by 1/λ: symmetric positive definite there), by
/// Jacobi-preconditioned conjugate gradients to a relative residual of
/// 1e-13 (a mass matrix: a few dozen iterations). Set up once for all
/// the basis vectors: the solid rows compacted (each solid region's
/// pressure group couples only to itself), their diagonal read once — per
/// vector, on the full pressure layout with a diagonal search each time,
/// this was most of the fast model's slope projections.
struct PressureMassSolver {
    /// The solid unknowns, in order.
    index: Vec<usize>,
    /// `P_s` on them (compact numbering).
    sub: CsrMatrix,
    diag: Vec<f64>,
}

impl PressureMassSolver {
    fn new(p: &CsrMatrix, solid: &[bool]) -> Result<Self, FsiError> {
        let index: Vec<usize> = (0..solid.len()).filter(|&i| solid[i]).collect();
        let mut compact = vec![usize::MAX; solid.len()];
        for (k, &i) in index.iter().enumerate() {
            compact[i] = k;
        }
        let mut sub = CsrMatrix {
            nrows: index.len(),
            ncols: index.len(),
            row_ptr: Vec::with_capacity(index.len() + 1),
            col: Vec::new(),
            val: Vec::new(),
        };
        sub.row_ptr.push(0);
        let mut diag = vec![0.0; index.len()];
        for (k, &i) in index.iter().enumerate() {
            for e in p.row_ptr[i]..p.row_ptr[i + 1] {
                let c = compact[p.col[e]];
                if c == usize::MAX {
                    continue; // (a fluid column: none in a solid's row)
                }
                if c == k {
                    diag[k] += p.val[e];
                }
                sub.col.push(c);
                sub.val.push(p.val[e]);
            }
            sub.row_ptr.push(sub.col.len());
        }
        if let Some(k) = (0..index.len()).find(|&k| !(diag[k] > 0.0)) {
            return Err(ReducedError::NoSolidPressureMass { unknown: index[k] }.into());
        }
        Ok(Self { index, sub, diag })
    }

    /// `z` (compact, on [`Self::index`]) for the compact right-hand side `y`.
    fn solve(&self, y: &[f64]) -> Result<Vec<f64>, FsiError> {
        let n = y.len();
        let mut x = vec![0.0; n];
        let norm_y = dot(y, y).sqrt();
        if norm_y == 0.0 {
            return Ok(x);
        }
        let precond =
            |r: &[f64]| -> Vec<f64> { r.iter().zip(&self.diag).map(|(r, d)| r / d).collect() };
        let mut r: Vec<f64> = y.to_vec();
        let mut z = precond(&r);
        let mut d = z.clone();
        let mut rz = dot(&r, &z);
        let mut ad = vec![0.0; n];
        for _ in 0..500 {
            self.sub.mul_vec(&d, &mut ad);
            let alpha = rz / dot(&d, &ad);
            for i in 0..n {
                x[i] += alpha * d[i];
                r[i] -= alpha * ad[i];
            }
            if dot(&r, &r).sqrt() <= 1e-13 * norm_y {
                return Ok(x);
            }
            z = precond(&r);
            let rz1 = dot(&r, &z);
            let beta = rz1 / rz;
            rz = rz1;
            for i in 0..n {
                d[i] = z[i] + beta * d[i];
            }
        }
        Err(ReducedError::PressureMassSolve { iterations: 500 }.into())
    }
}
