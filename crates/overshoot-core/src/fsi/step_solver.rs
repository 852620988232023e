//! The linear solver of the time step: one factorisation of the step
//! matrix, reused until the damping level changes.
//!
//! Two interchangeable back ends ([`LinearSolverKind`], switchable from the
//! scene's `[simulation] linear_solver`):
//!
//! - **LDLᵀ** (default): the prescribed unknowns are eliminated from rows
//!   and columns ([`Operators::symmetric_system`]), which keeps the saddle
//!   point matrix symmetric; faer's supernodal LDLᵀ with signed pivot
//!   regularisation and iterative refinement ([`SparseLdlt`]). The
//!   eliminated columns move to the right-hand side (`b_f −= A_fc g`).
//! - **LU**: the row-constrained matrix ([`Operators::system_matrix`]) with
//!   faer's sparse LU and partial pivoting ([`SparseLu`]) — the reference.
//!
//! Both solve the same equations; `tests` compares them step by step.
//!
//! ## Refactorisation for a new damping level
//!
//! The step matrix is affine in the damping level, `S(η) = S₀ + η S₁` on
//! one pattern, so at its first refactorisation the LDLᵀ back end keeps `S₀` and `S₁` (values only,
//! [`DampingPencil`]) and refactorises from `S₀ + η S₁` without assembling:
//! no triplets, no sort, no pattern check — measured at 40k unknowns the
//! assembly was ¾ of a refactorisation. `S₁ = θ D` is read off the damping
//! operator onto the factorised pattern and `S₀ = S(η₀) − η₀ S₁` off the
//! factorised matrix, so even the pencil costs no assembly.

use crate::fem::{CsrMatrix, LinearSolverKind, SolveError, SparseLdlt, SparseLu};

use super::nonlinear::SvkTangent;
use super::operators::Operators;

/// Adds the tangent's entries onto `val`, the values of a matrix with the
/// pattern of `pattern`; every entry must be in the pattern.
fn add_tangent(
    ops: &Operators,
    tangent: &SvkTangent,
    pattern: &CsrMatrix,
    val: &mut [f64],
) -> Result<(), SolveError> {
    let mut missing = false;
    tangent.for_each_entry(ops, |i, j, v| {
        let (a, b) = (pattern.row_ptr[i], pattern.row_ptr[i + 1]);
        match pattern.col[a..b].binary_search(&j) {
            Ok(k) => val[a + k] += v,
            Err(_) => missing = true,
        }
    });
    if missing {
        return Err(SolveError::PatternChanged);
    }
    Ok(())
}

/// [`add_tangent`] onto a matrix's own values.
fn add_tangent_in_place(
    ops: &Operators,
    tangent: &SvkTangent,
    matrix: &mut CsrMatrix,
) -> Result<(), SolveError> {
    let mut val = std::mem::take(&mut matrix.val);
    let added = add_tangent(ops, tangent, matrix, &mut val);
    matrix.val = val;
    added
}

/// A factorised step matrix.
pub(crate) enum StepSolver {
    Lu(SparseLu),
    Ldlt {
        ldlt: Box<SparseLdlt>,
        lift: CsrMatrix,
        /// The prescribed unknowns that `lift` reads (its columns).
        lifted: Vec<usize>,
        /// Built at the first refactorisation (a run that never
        /// refactorises does not pay for it); `Some(None)` when the two
        /// assemblies did not share a pattern (then every refactorisation
        /// assembles afresh).
        pencil: Option<Option<DampingPencil>>,
        /// `(Δt, θ, η)` of the current factorisation.
        factored: (f64, f64, f64),
        /// Whether the factorised matrix holds an SVK tangent term.
        tangent_in_factor: bool,
    },
}

/// The step matrix and lift as affine functions of the damping level η
/// for one `(Δt, θ)`: values `base + η · slope` on fixed patterns.
#[derive(Clone)]
pub(crate) struct DampingPencil {
    dt_s: f64,
    theta: f64,
    matrix_base: Vec<f64>,
    matrix_slope: Vec<f64>,
    lift_base: Vec<f64>,
    lift_slope: Vec<f64>,
}

impl DampingPencil {
    /// From the assemblies at two damping levels; `None` if their patterns
    /// differ.
    fn from_two_levels(
        dt_s: f64,
        theta: f64,
        (eta_a, a, lift_a): (f64, &CsrMatrix, &CsrMatrix),
        (eta_b, b, lift_b): (f64, &CsrMatrix, &CsrMatrix),
    ) -> Option<Self> {
        let same = |x: &CsrMatrix, y: &CsrMatrix| x.row_ptr == y.row_ptr && x.col == y.col;
        if !same(a, b) || !same(lift_a, lift_b) || eta_a == eta_b {
            return None;
        }
        let split = |va: &[f64], vb: &[f64]| -> (Vec<f64>, Vec<f64>) {
            let slope: Vec<f64> = va
                .iter()
                .zip(vb)
                .map(|(x, y)| (y - x) / (eta_b - eta_a))
                .collect();
            let base = va.iter().zip(&slope).map(|(x, s)| x - eta_a * s).collect();
            (base, slope)
        };
        let (matrix_base, matrix_slope) = split(&a.val, &b.val);
        let (lift_base, lift_slope) = split(&lift_a.val, &lift_b.val);
        Some(Self {
            dt_s,
            theta,
            matrix_base,
            matrix_slope,
            lift_base,
            lift_slope,
        })
    }

    /// From the factorised system itself: the slope is `θ D` (the only
    /// η-dependent term) placed on the system's pattern — free rows and
    /// columns into the matrix, free rows and prescribed columns into the
    /// lift — and the base is the factorised values minus `η₀` times it.
    /// No assembly (the damping lives on the zonule rows only); `None` if
    /// a damping entry is missing from the pattern.
    fn from_factored(
        ops: &Operators,
        (dt_s, theta, eta0): (f64, f64, f64),
        matrix: &CsrMatrix,
        lift: &CsrMatrix,
    ) -> Option<Self> {
        let mut matrix_slope = vec![0.0; matrix.val.len()];
        let mut lift_slope = vec![0.0; lift.val.len()];
        let d = &ops.damp;
        for i in 0..d.nrows {
            if ops.is_fixed_unknown(i) {
                continue;
            }
            for q in d.row_ptr[i]..d.row_ptr[i + 1] {
                let j = d.col[q];
                let (target, slope) = if ops.is_fixed_unknown(j) {
                    (lift, &mut lift_slope)
                } else {
                    (matrix, &mut matrix_slope)
                };
                let (a, b) = (*target.row_ptr.get(i)?, *target.row_ptr.get(i + 1)?);
                let k = target.col[a..b].binary_search(&j).ok()?;
                slope[a + k] += theta * d.val[q];
            }
        }
        let base = |val: &[f64], slope: &[f64]| -> Vec<f64> {
            val.iter().zip(slope).map(|(v, s)| v - eta0 * s).collect()
        };
        Some(Self {
            dt_s,
            theta,
            matrix_base: base(&matrix.val, &matrix_slope),
            matrix_slope,
            lift_base: base(&lift.val, &lift_slope),
            lift_slope,
        })
    }

    /// From η = 0 (the base exactly) and a level so large that the damping
    /// dominates its entries (the slope then carries only the damping's own
    /// rounding).
    /// The two assemblies are independent and run on two threads.
    fn assemble(ops: &Operators, dt_s: f64, theta: f64) -> Option<Self> {
        let eta_big = 1e6;
        let (zero, big) = std::thread::scope(|scope| {
            let zero = scope.spawn(|| ops.symmetric_system(dt_s, theta, 0.0));
            let big = ops.symmetric_system(dt_s, theta, eta_big);
            (zero.join(), big)
        });
        // a panic in the assembly is a bug: let it surface as one
        let zero = zero.unwrap_or_else(|e| std::panic::resume_unwind(e));
        Self::from_two_levels(
            dt_s,
            theta,
            (0.0, &zero.matrix, &zero.lift),
            (eta_big, &big.matrix, &big.lift),
        )
    }

    fn values(base: &[f64], slope: &[f64], eta: f64) -> Vec<f64> {
        base.iter().zip(slope).map(|(b, s)| b + eta * s).collect()
    }
}

fn lift_columns(lift: &CsrMatrix) -> Vec<usize> {
    let mut cols = lift.col.clone();
    cols.sort_unstable();
    cols.dedup();
    cols
}

impl StepSolver {
    /// Assembles and factorises the step matrix for `(dt, θ, η)`.
    pub(crate) fn factor(
        ops: &Operators,
        kind: LinearSolverKind,
        dt_s: f64,
        theta: f64,
        eta_pa_s: f64,
    ) -> Result<Self, SolveError> {
        Ok(match kind {
            LinearSolverKind::Lu => {
                Self::Lu(SparseLu::factor(&ops.system_matrix(dt_s, theta, eta_pa_s))?)
            }
            LinearSolverKind::Ldlt => {
                let sys = ops.symmetric_system(dt_s, theta, eta_pa_s);
                Self::Ldlt {
                    ldlt: Box::new(SparseLdlt::factor(&sys.matrix, sys.pivot_signs)?),
                    lifted: lift_columns(&sys.lift),
                    lift: sys.lift,
                    pencil: None,
                    factored: (dt_s, theta, eta_pa_s),
                    tangent_in_factor: false,
                }
            }
        })
    }

    /// An independent copy of an LDLᵀ step solver (symbolic part shared,
    /// see [`SparseLdlt::clone_factor`]); `None` for LU, whose factors
    /// faer does not let us copy.
    pub(crate) fn clone_factor(&self) -> Option<Self> {
        match self {
            Self::Lu(_) => None,
            Self::Ldlt {
                ldlt,
                lift,
                lifted,
                pencil,
                factored,
                tangent_in_factor,
            } => Some(Self::Ldlt {
                ldlt: Box::new(ldlt.clone_factor()),
                lift: lift.clone(),
                lifted: lifted.clone(),
                pencil: pencil.clone(),
                factored: *factored,
                tangent_in_factor: *tangent_in_factor,
            }),
        }
    }

    /// Numeric refactorisation for a new damping level (same pattern).
    pub(crate) fn refactor(
        &mut self,
        ops: &Operators,
        dt_s: f64,
        theta: f64,
        eta_pa_s: f64,
    ) -> Result<(), SolveError> {
        self.refactor_with_tangent(ops, dt_s, theta, eta_pa_s, None)
    }

    /// As [`refactor`](Self::refactor), with the St. Venant–Kirchhoff
    /// tangent term `T` added to the free rows and columns (Newton steps;
    /// the lift stays the linear one, see [`SvkTangent`]). `T` lives on the
    /// stiffness and divergence pattern, so the pattern does not change.
    pub(crate) fn refactor_with_tangent(
        &mut self,
        ops: &Operators,
        dt_s: f64,
        theta: f64,
        eta_pa_s: f64,
        tangent: Option<&SvkTangent>,
    ) -> Result<(), SolveError> {
        match self {
            Self::Lu(lu) => {
                let mut matrix = ops.system_matrix(dt_s, theta, eta_pa_s);
                if let Some(t) = tangent {
                    add_tangent_in_place(ops, t, &mut matrix)?;
                }
                lu.refactor(&matrix)
            }
            Self::Ldlt {
                ldlt,
                lift,
                lifted,
                pencil,
                factored,
                tangent_in_factor,
            } => {
                let was = *factored;
                *factored = (dt_s, theta, eta_pa_s);
                // the pencil is read off a factorised matrix only while
                // that matrix is the linear one
                let linear_factor = !*tangent_in_factor;
                *tangent_in_factor = tangent.is_some();
                let p = pencil.get_or_insert_with(|| {
                    linear_factor
                        .then(|| DampingPencil::from_factored(ops, was, ldlt.matrix(), lift))
                        .flatten()
                        .or_else(|| DampingPencil::assemble(ops, dt_s, theta))
                });
                match p.as_ref().filter(|p| p.dt_s == dt_s && p.theta == theta) {
                    Some(p) => {
                        lift.val = DampingPencil::values(&p.lift_base, &p.lift_slope, eta_pa_s);
                        let mut val =
                            DampingPencil::values(&p.matrix_base, &p.matrix_slope, eta_pa_s);
                        if let Some(t) = tangent {
                            add_tangent(ops, t, ldlt.matrix(), &mut val)?;
                        }
                        ldlt.refactor_values(&val)
                    }
                    None => {
                        let mut sys = ops.symmetric_system(dt_s, theta, eta_pa_s);
                        *lifted = lift_columns(&sys.lift);
                        *lift = sys.lift;
                        if let Some(t) = tangent {
                            add_tangent_in_place(ops, t, &mut sys.matrix)?;
                        }
                        ldlt.refactor(&sys.matrix)
                    }
                }
            }
        }
    }

    /// Solves the step system in place. `x` holds the right-hand side of
    /// the free rows and the prescribed values at the prescribed unknowns
    /// (as the row-constrained system expects); it becomes the solution.
    pub(crate) fn solve_in_place(&self, x: &mut [f64]) -> Result<(), SolveError> {
        match self {
            Self::Lu(lu) => lu.solve_in_place(x),
            Self::Ldlt {
                ldlt, lift, lifted, ..
            } => {
                // the prescribed values, read before they are lifted (most
                // scenes prescribe only zeros: then nothing moves)
                if lifted.iter().any(|&j| x[j] != 0.0) {
                    let mut g = vec![0.0; x.len()];
                    for &j in lifted {
                        g[j] = x[j];
                    }
                    lift.mul_vec_add(-1.0, &g, x);
                }
                ldlt.solve_in_place(x)
            }
        }
    }

    /// Two solves as [`Self::solve_in_place`] makes them; LDLᵀ with
    /// homogeneous prescribed values sweeps its factor once for both.
    pub(crate) fn solve_pair_in_place(
        &self,
        x0: &mut [f64],
        x1: &mut [f64],
    ) -> Result<(), SolveError> {
        match self {
            Self::Ldlt { ldlt, lifted, .. }
                if lifted
                    .iter()
                    .all(|&j| x0.get(j) == Some(&0.0) && x1.get(j) == Some(&0.0)) =>
            {
                ldlt.solve_pair_in_place(x0, x1)
            }
            _ => {
                self.solve_in_place(x0)?;
                self.solve_in_place(x1)
            }
        }
    }

    /// Stored entries of the factor L of LDLᵀ; 0 for LU (faer 0.24 does not
    /// expose the size of its supernodal LU factors).
    pub(crate) fn factor_entries(&self) -> usize {
        match self {
            Self::Lu(_) => 0,
            Self::Ldlt { ldlt, .. } => ldlt.factor_nnz(),
        }
    }

    /// Refinement steps the LDLᵀ back end needed so far (0 for LU).
    pub(crate) fn refinements(&self) -> usize {
        match self {
            Self::Lu(_) => 0,
            Self::Ldlt { ldlt, .. } => ldlt.refinements(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fsi::params::FsiParams;
    use crate::fsi::rotation::RotationProfile;
    use crate::fsi::solver::FsiSolver;
    use crate::mesh::TriMesh;
    use crate::verification::channel_mesh::{ChannelResolution, channel_mesh};
    use crate::verification::eye_checks;
    use crate::verification::turek_hron::channel_params;

    fn run(
        mesh: &TriMesh,
        mut params: FsiParams,
        kind: LinearSolverKind,
        steps: usize,
    ) -> FsiSolver {
        params.linear_solver = kind;
        let mut s = FsiSolver::new(mesh, params).unwrap();
        for _ in 0..steps {
            s.step().unwrap();
        }
        s
    }

    fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
        a.iter()
            .zip(b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    }

    /// The rotating toy eye (8 rings) with Table 3 damping on the lens.
    fn damped_toy_eye() -> (TriMesh, FsiParams) {
        let mesh = eye_checks::toy_eye_mesh(8);
        let mut params = eye_checks::toy_eye_params(
            eye_checks::lens_material(),
            RotationProfile::default(),
            1.0,
            0.5,
        );
        params.damping = Some(eye_checks::lens_damping());
        (mesh, params)
    }

    #[test]
    fn ldlt_and_lu_give_the_same_steps_on_the_rotating_toy_eye() {
        let (mesh, mut params) = damped_toy_eye();
        params.time.dt_s = 2e-4;
        let lu = run(&mesh, params.clone(), LinearSolverKind::Lu, 40);
        let ldlt = run(&mesh, params, LinearSolverKind::Ldlt, 40);
        let dv = max_rel_diff(&lu.state.v, &ldlt.state.v);
        let du = max_rel_diff(&lu.state.u, &ldlt.state.u);
        let dp = max_rel_diff(&lu.state.p, &ldlt.state.p);
        // Both back ends solve each step to a backward error of ~1e-15; the
        // step matrix's condition number (~1e8: stiff lens next to water)
        // lets their forward errors differ by ~3e-7 of the largest value
        // (measured), so agreement is asserted at 1e-5.
        assert!(
            dv < 1e-5 && du < 1e-5 && dp < 1e-5,
            "dv {dv:e} du {du:e} dp {dp:e}"
        );
        assert!(
            lu.state.u.iter().any(|u| u.abs() > 1e-9),
            "the eye must move"
        );
    }

    #[test]
    fn ldlt_moves_prescribed_inflow_to_the_right_hand_side_like_lu() {
        // parabolic inflow with a time ramp: nonzero prescribed values, so
        // the eliminated columns (`lift`) carry the forcing
        let mesh = channel_mesh(ChannelResolution::level(0), false).unwrap();
        let mut params = channel_params(0.2, false);
        params.time.dt_s = 0.05;
        let lu = run(&mesh, params.clone(), LinearSolverKind::Lu, 15);
        let ldlt = run(&mesh, params, LinearSolverKind::Ldlt, 15);
        let dv = max_rel_diff(&lu.state.v, &ldlt.state.v);
        let dp = max_rel_diff(&lu.state.p, &ldlt.state.p);
        assert!(dv < 1e-8 && dp < 1e-8, "dv {dv:e} dp {dp:e}");
        assert!(
            ldlt.state.v.iter().any(|v| v.abs() > 0.05),
            "the flow must start"
        );
    }

    #[test]
    fn the_pencil_read_off_the_factorised_system_equals_the_assembled_one() {
        let (mesh, params) = damped_toy_eye();
        let solver = FsiSolver::new(&mesh, params).unwrap();
        let ops = &solver.ops;
        let (dt, th, eta0) = (2e-4, 0.5, 120.0);
        let sys = ops.symmetric_system(dt, th, eta0);
        let read = DampingPencil::from_factored(ops, (dt, th, eta0), &sys.matrix, &sys.lift)
            .expect("every damping entry is on the pattern");
        let assembled = DampingPencil::assemble(ops, dt, th).expect("one pattern");
        let slope_scale = read
            .matrix_slope
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(slope_scale > 0.0, "the toy eye is damped");
        // the assembled slope carries the rounding of a difference at
        // η = 10⁶; the read one is θD exactly
        assert!(max_rel_diff(&read.matrix_slope, &assembled.matrix_slope) < 1e-9);
        assert!(max_rel_diff(&read.matrix_base, &assembled.matrix_base) < 1e-12);
        assert!(
            read.lift_slope.is_empty()
                || max_rel_diff(&read.lift_slope, &assembled.lift_slope) < 1e-9
        );
        assert!(
            read.lift_base.is_empty()
                || max_rel_diff(&read.lift_base, &assembled.lift_base) < 1e-12
        );
    }

    #[test]
    fn refactorisation_from_the_damping_pencil_equals_a_fresh_assembly() {
        let (mesh, params) = damped_toy_eye();
        let solver = FsiSolver::new(&mesh, params).unwrap();
        let ops = &solver.ops;
        let (dt, th) = (2e-4, 0.5);
        let mut moved = StepSolver::factor(ops, LinearSolverKind::Ldlt, dt, th, 400.0).unwrap();
        moved.refactor(ops, dt, th, 7.5).unwrap();
        assert!(
            matches!(
                &moved,
                StepSolver::Ldlt {
                    pencil: Some(Some(_)),
                    ..
                }
            ),
            "the two assemblies share a pattern"
        );
        let fresh = StepSolver::factor(ops, LinearSolverKind::Ldlt, dt, th, 7.5).unwrap();
        let values = |s: &StepSolver| match s {
            StepSolver::Ldlt { ldlt, lift, .. } => (ldlt.matrix().val.clone(), lift.val.clone()),
            StepSolver::Lu(_) => unreachable!("LDLᵀ was asked for"),
        };
        let ((ma, la), (mb, lb)) = (values(&moved), values(&fresh));
        // the same matrix to the rounding of its assembly
        assert!(
            max_rel_diff(&mb, &ma) < 1e-14,
            "{:e}",
            max_rel_diff(&mb, &ma)
        );
        assert!(la.is_empty() || max_rel_diff(&lb, &la) < 1e-14);
        let n = ops.n();
        let rhs: Vec<f64> = (0..n)
            .map(|i| ((i * 37 % 101) as f64 - 50.0) * 1e-3)
            .collect();
        let (mut a, mut b) = (rhs.clone(), rhs.clone());
        moved.solve_in_place(&mut a).unwrap();
        fresh.solve_in_place(&mut b).unwrap();
        // solutions agree to what the matrix's conditioning (~1e8) allows
        let d = max_rel_diff(&b, &a);
        assert!(d < 1e-7, "pencil vs fresh: {d:e}");
        // and the level matters: the solve at 400 Pa·s differs
        let mut c = rhs;
        StepSolver::factor(ops, LinearSolverKind::Ldlt, dt, th, 400.0)
            .unwrap()
            .solve_in_place(&mut c)
            .unwrap();
        assert!(max_rel_diff(&b, &c) > 1e-6);
    }
}
