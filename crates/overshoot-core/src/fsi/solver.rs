//! The monolithic time stepper (θ-scheme) — see the module doc of
//! [`fsi`](super) for the equations. One solver instance per thread; no
//! globals.

use std::time::Instant;

use crate::fem::SolveError;
use crate::fem::local;
use crate::fem::space::P2Space;
use crate::mesh::TriMesh;

use super::error::FsiError;
use super::locate::{RigidFit, interpolate, locate};
use super::nonlinear::{SvkTangent, svk_energy_remainder, svk_remainder_forces};
use super::operators::{ElemMaterial, Operators};
use super::output::{
    EnergyStep, FieldFrame, ForceHistory, ForceSample, FsiOutput, LensPose, ProbeHistory,
    ProbeSample, RunControl, RunStats,
};
use super::params::FsiParams;
use super::products::StateProducts;
use super::step_solver::StepSolver;
use super::svk_newton::{
    self, Iterate, MAX_REBUILDS_PER_STEP, REFRESH_AFTER_CORRECTIONS, SvkNewton,
};

/// State of the discrete system at one time level.
#[derive(Clone, Debug)]
pub struct FsiState {
    pub t_s: f64,
    pub step: usize,
    /// Velocity relative to the rotating frame, `[x (n_v), y (n_v)]`.
    pub v: Vec<f64>,
    /// Previous velocity (for the explicit extrapolation).
    pub v_prev: Vec<f64>,
    /// Displacement `u = ∫ v dt`.
    pub u: Vec<f64>,
    /// Pressure unknowns at the last θ-point (perturbation from IOP).
    pub p: Vec<f64>,
    /// Solid pressure at the time level (`−λ div u` in weak form).
    pub p_level: Vec<f64>,
}

struct ForceSet {
    name: String,
    on_body: Vec<bool>,
    elems: Vec<usize>,
}

#[derive(Clone, Debug)]
pub(super) struct LensSetup {
    pub(super) fit: RigidFit,
    pub(super) pivot: [f64; 2],
    pub(super) axis: [f64; 2],
}

impl LensSetup {
    /// The lens pose for displacements `u` (layout `[x (n), y (n)]`) read
    /// through `fit` (this setup's fit, or one renumbered to a compact `u`).
    pub(super) fn pose(&self, fit: &RigidFit, u: &[f64], n: usize, t_s: f64) -> LensPose {
        let (phi, d) = fit.fit(u, n, self.pivot);
        self.pose_of_motion(phi, d, t_s)
    }

    /// The lens pose for a fitted rigid motion: rotation `phi` (rad) and
    /// displacement `d` (m) of the pivot.
    pub(super) fn pose_of_motion(&self, phi: f64, d: [f64; 2], t_s: f64) -> LensPose {
        let perp = [-self.axis[1], self.axis[0]];
        LensPose {
            t_s,
            dec_mm: 1e3 * (d[0] * perp[0] + d[1] * perp[1]),
            axial_mm: 1e3 * (d[0] * self.axis[0] + d[1] * self.axis[1]),
            tilt_deg: phi.to_degrees(),
        }
    }
}

/// The damping level a run starts at and whether it stays there: the
/// scene's fixed level, or `C(0)` raised by half the tolerance band.
pub(super) fn initial_damping_level(params: &FsiParams) -> (f64, bool) {
    let fixed = params.damping.as_ref().and_then(|d| d.fixed_level_pa_s);
    let eta = params.damping.as_ref().map_or(0.0, |d| {
        fixed.unwrap_or_else(|| d.c_pa_s(0.0) * (1.0 + 0.5 * d.level_tolerance))
    });
    (eta, fixed.is_some())
}

/// The divergence test of every step: the mechanical energy `total_j`
/// (kinetic + elastic, J/m) must stay finite and below `limit` × the
/// energy put in so far (`input_j`); otherwise what went wrong.
pub(super) fn energy_growth(total_j: f64, input_j: f64, limit: f64) -> Option<String> {
    (!total_j.is_finite() || total_j > limit * input_j + 1e-30)
        .then(|| format!("energy {total_j:.3e} J/m exceeds {limit}× the input"))
}

/// One simulation: operators, factorisation, state and outputs.
pub struct FsiSolver {
    pub params: FsiParams,
    pub ops: Operators,
    pub(super) lu: StepSolver,
    pub(super) eta_level: f64,
    pub state: FsiState,
    fluid_elems: Vec<usize>,
    force_sets: Vec<ForceSet>,
    pub(super) probes: Vec<(usize, usize, [f64; 2])>,
    pub(super) lens: Option<LensSetup>,
    pub output: FsiOutput,
    energy0_j: f64,
    energy_in_j: f64,
    pub(super) n_vertices: usize,
    last_r: Vec<f64>,
    pub(super) extra_load: Option<ExtraLoad>,
    /// Set by [`FsiSolver::fix_damping_level`]: never refactorise.
    pub(super) fixed_level: bool,
    /// `(step, kinetic, elastic)` of the current state, so each step
    /// evaluates the energies of the new level only.
    energy_cache: Option<(usize, f64, f64)>,
    /// Operator products of the current state (see [`super::products`]);
    /// recomputed when their step does not match the state's.
    products: Option<StateProducts>,
    /// Wall time spent in the triangular solves (s), for the benchmarks.
    solve_s: f64,
    /// `Bᵀ` restricted to the fixed velocity rows (for the wall work).
    div_t_fixed: Vec<Vec<(usize, f64)>>,
    /// Tangent and refresh state of the SVK Newton iterations.
    svk: SvkNewton,
    /// `∫ ρ φ_i` per velocity dof (N·s²/m⁴ · m² = kg/m), for gravity;
    /// empty without it.
    rho_phi: Vec<f64>,
}

/// Extra body force per unit volume `f(t_s, x_m, region) → [N/m³]`
/// (manufactured solutions, gravity, ...).
pub type ExtraLoad = Box<dyn Fn(f64, [f64; 2], usize) -> [f64; 2] + Send + Sync>;

impl FsiSolver {
    /// Validates, assembles and factorises with straight-sided P2 elements.
    pub fn new(mesh: &TriMesh, params: FsiParams) -> Result<Self, FsiError> {
        params.validate_for_mesh(mesh)?;
        Self::with_space(mesh, params, P2Space::new(mesh))
    }

    /// As [`new`](Self::new) with a prepared P2 space (e.g. curved boundaries).
    pub fn with_space(
        mesh: &TriMesh,
        params: FsiParams,
        vspace: P2Space,
    ) -> Result<Self, FsiError> {
        Self::with_space_at_level(mesh, params, vspace, None)
    }

    /// As [`new`](Self::new), factorised at the damping level `eta_pa_s`
    /// instead of the run's starting level (for a caller that refactorises
    /// at levels of its own before stepping, e.g. the reduced model).
    pub(super) fn new_at_level(
        mesh: &TriMesh,
        params: FsiParams,
        eta_pa_s: f64,
    ) -> Result<Self, FsiError> {
        Self::with_space_at_level(mesh, params, P2Space::new(mesh), Some(eta_pa_s))
    }

    fn with_space_at_level(
        mesh: &TriMesh,
        params: FsiParams,
        vspace: P2Space,
        eta_override: Option<f64>,
    ) -> Result<Self, FsiError> {
        params.validate_for_mesh(mesh)?;
        let clock = Instant::now();
        let ops = Operators::assemble(mesh, &params, vspace)?;
        let assemble_s = clock.elapsed().as_secs_f64();
        let (eta_level, fixed_level) = initial_damping_level(&params);
        let eta_level = eta_override.unwrap_or(eta_level);
        let clock = Instant::now();
        let lu = StepSolver::factor(
            &ops,
            params.linear_solver,
            params.time.dt_s,
            params.time.theta,
            eta_level,
        )?;
        let factor_s = clock.elapsed().as_secs_f64();
        let n_v = ops.n_v;
        // at rest in the inertial frame: relative velocity −Ω(0) × (x − x_c)
        let w0 = params.rotation.omega_rad_s(0.0);
        let c = params.rotation_centre_m;
        let mut v = vec![0.0; 2 * n_v];
        for (d, x) in ops.vspace.dof_coords.iter().enumerate() {
            v[d] = w0 * (x[1] - c[1]);
            v[n_v + d] = -w0 * (x[0] - c[0]);
        }
        for (i, g) in ops.dirichlet_values(0.0).collect::<Vec<_>>() {
            v[i] = g;
        }
        let fluid_elems: Vec<usize> = (0..ops.elem.len())
            .filter(|&t| matches!(ops.elem[t], ElemMaterial::Fluid { .. }))
            .collect();
        let mut force_sets = Vec::new();
        for name in &params.force_boundaries {
            let b = mesh.boundary_index(name).expect("validated");
            let mut on_body = vec![false; n_v];
            for d in ops.vspace.boundary_dofs(mesh, b) {
                on_body[d] = true;
            }
            let elems = fluid_elems
                .iter()
                .copied()
                .filter(|&t| ops.vspace.elem_dofs[t].iter().any(|&d| on_body[d]))
                .collect();
            force_sets.push(ForceSet {
                name: name.clone(),
                on_body,
                elems,
            });
        }
        let mut probes = Vec::new();
        let mut histories = Vec::new();
        for (k, pr) in params.probes.iter().enumerate() {
            if let Some((t, r)) = locate(mesh, pr.position_m) {
                probes.push((k, t, r));
            }
            histories.push(ProbeHistory {
                name: pr.name.clone(),
                position_m: pr.position_m,
                samples: Vec::new(),
            });
        }
        let lens = params.lens.as_ref().map(|l| {
            let region = mesh.region_index(&l.region).expect("validated");
            let n = (l.optical_axis[0].powi(2) + l.optical_axis[1].powi(2))
                .sqrt()
                .max(1e-300);
            LensSetup {
                fit: RigidFit::for_region(mesh, region),
                pivot: l.pivot_m,
                axis: [l.optical_axis[0] / n, l.optical_axis[1] / n],
            }
        });
        let n_p = ops.n_p;
        let output = FsiOutput {
            probes: histories,
            forces: force_sets
                .iter()
                .map(|f| ForceHistory {
                    boundary: f.name.clone(),
                    samples: Vec::new(),
                })
                .collect(),
            stats: RunStats {
                n_unknowns: ops.n(),
                n_velocity_dofs: 2 * n_v,
                n_pressure_dofs: n_p,
                factor_entries: lu.factor_entries(),
                factorisations: 1,
                assemble_s,
                factor_s,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut solver = Self {
            lu,
            eta_level,
            state: FsiState {
                t_s: 0.0,
                step: 0,
                v_prev: v.clone(),
                v,
                u: vec![0.0; 2 * n_v],
                p: vec![0.0; n_p],
                p_level: vec![0.0; n_p],
            },
            fluid_elems,
            force_sets,
            probes,
            lens,
            output,
            energy0_j: 0.0,
            energy_in_j: 0.0,
            n_vertices: mesh.nodes.len(),
            last_r: Vec::new(),
            extra_load: None,
            fixed_level,
            energy_cache: None,
            products: None,
            solve_s: 0.0,
            div_t_fixed: Vec::new(),
            svk: SvkNewton::default(),
            rho_phi: Vec::new(),
            params,
            ops,
        };
        solver.energy0_j = solver.kinetic_j(&solver.state.v);
        solver.div_t_fixed = fixed_rows_of_transpose(&solver.ops);
        if solver.params.gravity.is_some() {
            // ∫ ρ φ_i = Σ_j M_ij (the P2 basis sums to one)
            let m = &solver.ops.mass;
            solver.rho_phi = (0..n_v)
                .map(|i| m.val[m.row_ptr[i]..m.row_ptr[i + 1]].iter().sum())
                .collect();
        }
        Ok(solver)
    }

    fn kinetic_j(&self, v: &[f64]) -> f64 {
        let n_v = self.ops.n_v;
        let mut mv = vec![0.0; n_v];
        let mut e = 0.0;
        for c in 0..2 {
            self.ops.mass.mul_vec(&v[c * n_v..(c + 1) * n_v], &mut mv);
            e += 0.5 * dot(&v[c * n_v..(c + 1) * n_v], &mv);
        }
        e
    }

    /// Elastic energy `½ uᵀK u + ½ pᵀ P_s p` with `ku = K u` given, plus the
    /// St. Venant–Kirchhoff energy beyond the linear one when that is on
    /// ([`svk_energy_remainder`]).
    fn elastic_j(&self, ku: &[f64], u: &[f64], p_level: &[f64]) -> Result<f64, FsiError> {
        let mut pp = vec![0.0; p_level.len()];
        self.ops.pmass.mul_vec(p_level, &mut pp);
        let nonlinear = if self.params.geometric_nonlinearity {
            svk_energy_remainder(&self.ops, u)?
        } else {
            0.0
        };
        Ok(0.5 * dot(u, ku) + 0.5 * dot(p_level, &pp) + nonlinear)
    }

    /// `∫ ρ (v·∇)v · φ` over fluid triangles.
    fn convection(&self, v: &[f64]) -> Result<Vec<f64>, FsiError> {
        let mut out = vec![0.0; 2 * self.ops.n_v];
        for &t in &self.fluid_elems {
            let qps = self.ops.qps(t)?;
            let idx: [usize; 12] = std::array::from_fn(|l| self.ops.vidx(t, l));
            let vl = idx.map(|i| v[i]);
            let r = local::convection_p2(&qps, self.ops.elem[t].rho(), &vl);
            for l in 0..12 {
                out[idx[l]] += r[l];
            }
        }
        Ok(out)
    }

    /// Advances one step Δt.
    pub fn step(&mut self) -> Result<EnergyStep, FsiError> {
        let clock = Instant::now();
        let (dt, th) = (self.params.time.dt_s, self.params.time.theta);
        let ops = &self.ops;
        let (n_v, n_p, n) = (ops.n_v, ops.n_p, ops.n());
        let st = &self.state;
        let t0 = st.t_s;
        let tth = t0 + th * dt;
        let t1 = t0 + dt;
        let omega = self.params.rotation.omega_rad_s(tth);
        // Euler and centrifugal loads from the step means of α and ω² (exact
        // impulse across the trapezoid's kinks, see `RotationProfile::step_means`)
        let means = self.params.rotation.step_means(t0, t1);
        let (alpha, omega_sq) = (means.alpha_rad_s2, means.omega_sq_rad2_s2);
        let v_star: Vec<f64> = if st.step == 0 {
            st.v.clone()
        } else {
            st.v.iter()
                .zip(&st.v_prev)
                .map(|(a, b)| a + th * (a - b))
                .collect()
        };
        let prod = match self.products.take() {
            Some(p) if p.step == st.step => p,
            _ => StateProducts::of_state(&self.ops, &self.state),
        };
        // SVK: the predicted θ-point x⁰ = (v⁰, p), u_θ(v⁰) = u + θΔt v*
        let svk_on = self.params.geometric_nonlinearity;
        let u_star: Vec<f64> = if svk_on {
            st.u.iter()
                .zip(&v_star)
                .map(|(u, v)| u + th * dt * v)
                .collect()
        } else {
            Vec::new()
        };
        // damping level: refactor when C(t) leaves the tolerance band
        let eta = self.params.damping.as_ref().map_or(0.0, |d| d.c_pa_s(tth));
        let mut refactor = svk_on && self.svk.refresh_due;
        if let Some(d) = self.params.damping.as_ref().filter(|_| !self.fixed_level) {
            // keep η_k ≥ C(t): the explicit remainder (C − η_k) D v^n is then
            // non-positive, which keeps the IMEX split stable for stiff modes
            // (a positive explicit part makes Crank–Nicolson unstable).
            if eta > self.eta_level || eta < self.eta_level / (1.0 + d.level_tolerance) {
                self.eta_level = eta * (1.0 + 0.5 * d.level_tolerance);
                refactor = true;
            }
        }
        if refactor {
            let c = Instant::now();
            if svk_on {
                self.svk.tangent = Some(SvkTangent::at(&self.ops, &u_star, &st.p, dt, th)?);
                self.svk.refresh_due = false;
                self.output.stats.tangent_factorisations += 1;
            }
            let refactored = self.lu.refactor_with_tangent(
                &self.ops,
                dt,
                th,
                self.eta_level,
                self.svk.tangent.as_ref(),
            );
            if let Err(e) = refactored {
                return Err(self.tangent_factor_error(t1, e));
            }
            self.output.stats.factor_s += c.elapsed().as_secs_f64();
            self.output.stats.factorisations += 1;
        }
        let ops = &self.ops;
        let st = &self.state;
        let eta_l = self.eta_level;
        let mut forces = vec![0.0; 2 * n_v]; // F_body + F_Coriolis − N − (η − η_l) D v*
        // Euler and centrifugal: F = ρ(ᾱ y + ω²‾ x, −ᾱ x + ω²‾ y)
        for i in 0..n_v {
            forces[i] += alpha * ops.gy[i] + omega_sq * ops.gx[i];
            forces[n_v + i] += -alpha * ops.gx[i] + omega_sq * ops.gy[i];
        }
        // Coriolis −2ρ Ω × v* = 2ρω (v_y, −v_x), with M v* from the kept
        // products (v* = v + θ(v − v_prev) is linear in them)
        if omega != 0.0 {
            let extrapolate = if st.step == 0 { 0.0 } else { th };
            for i in 0..n_v {
                let mvs = |j: usize| prod.mv[j] + extrapolate * (prod.mv[j] - prod.mv_prev[j]);
                forces[i] += 2.0 * omega * mvs(n_v + i);
                forces[n_v + i] -= 2.0 * omega * mvs(i);
            }
        }
        if let Some(g) = &self.params.gravity {
            // the lab vector in the rotating frame, R(−θ) g, ramped
            let [gx, gy] = g.in_frame(self.params.rotation.angle_rad(tth), tth);
            for (i, m) in self.rho_phi.iter().enumerate() {
                forces[i] += gx * m;
                forces[n_v + i] += gy * m;
            }
        }
        if let Some(load) = &self.extra_load {
            for t in 0..ops.elem.len() {
                if ops.elem[t] == ElemMaterial::Rigid {
                    continue;
                }
                let qps = ops.qps(t)?;
                let region = ops.tri_region[t];
                let r = local::load_p2(&qps, |x| load(tth, x, region));
                for l in 0..12 {
                    forces[ops.vidx(t, l)] += r[l];
                }
            }
        }
        // the body work counts the loads only: the SVK remainder's work is
        // in the elastic energy (`elastic_j`)
        let body = forces.clone();
        // St. Venant–Kirchhoff remainder, first at the extrapolated θ-point
        // with the last θ-point pressure (see `nonlinear`)
        let mut nl_old = if svk_on {
            let nl = svk_remainder_forces(ops, &u_star, &st.p)?;
            for (f, n) in forces.iter_mut().zip(&nl.force) {
                *f -= n;
            }
            Some(nl)
        } else {
            None
        };
        let conv = if self.params.convection {
            Some(self.convection(&v_star)?)
        } else {
            None
        };
        if let Some(c) = &conv {
            for (f, ci) in forces.iter_mut().zip(c) {
                *f -= ci;
            }
        }
        let damp_expl: Vec<f64> = if eta != eta_l {
            prod.dv.iter().map(|d| (eta - eta_l) * d).collect()
        } else {
            vec![0.0; 2 * n_v]
        };
        if eta != eta_l {
            for (f, d) in forces.iter_mut().zip(&damp_expl) {
                *f -= d;
            }
        }
        // M v/Δt − (1−θ)(A + η_l D) v − K w + forces, K w = K u + θ(1−θ)Δt K v
        let w_coef = th * (1.0 - th) * dt;
        let mut rhs = vec![0.0; n];
        for i in 0..2 * n_v {
            rhs[i] = prod.mv[i] / dt
                - (1.0 - th) * (prod.av[i] + eta_l * prod.dv[i])
                - (prod.ku[i] + w_coef * prod.kv[i])
                + forces[i];
        }
        for k in 0..n_p {
            let svk = nl_old.as_ref().map_or(0.0, |nl| nl.constraint[k]);
            rhs[2 * n_v + k] = if ops.p_solid[k] {
                (prod.bu[k] + w_coef * prod.bv[k] + svk) / (th * th * dt)
            } else {
                0.0
            };
        }
        for (i, g) in ops.dirichlet_values(t1) {
            rhs[i] = g;
        }
        if let Some(k) = ops.pinned {
            rhs[k] = 0.0;
        }
        // Newton form of the first solve: J x¹ = b + g(x⁰) + T x⁰
        let x_pred: Option<Vec<f64>> = self.svk.tangent.as_ref().filter(|_| svk_on).map(|t| {
            let mut x0: Vec<f64> = (0..2 * n_v)
                .map(|i| (v_star[i] - (1.0 - th) * st.v[i]) / th)
                .collect();
            x0.extend_from_slice(&st.p);
            for (r, tx) in rhs.iter_mut().zip(t.apply(ops, &x0)) {
                *r += tx;
            }
            x0
        });
        let mut x = rhs;
        let solve_clock = Instant::now();
        let solved = self.lu.solve_in_place(&mut x);
        self.solve_s += solve_clock.elapsed().as_secs_f64();
        if let Err(e) = solved {
            return Err(match e {
                SolveError::NonFinite => {
                    self.diverged(t1, "NaN or infinity in the solution".into())
                }
                other if svk_on => {
                    let hint = self.svk_solver_hint();
                    self.diverged(
                        t1,
                        format!(
                            "linear solve with the St. Venant–Kirchhoff tangent: {other}{hint}"
                        ),
                    )
                }
                other => other.into(),
            });
        }
        let ops = &self.ops;
        // prescribed values exactly (pivoting leaves round-off at fixed dofs)
        for (i, g) in ops.dirichlet_values(t1) {
            x[i] = g;
        }
        // SVK: Newton corrections at the new θ-point (see `svk_newton`)
        if let Some(remainder) = nl_old.as_mut() {
            let mut t_dx = match (&self.svk.tangent, &x_pred) {
                (Some(t), Some(x0)) => {
                    let d: Vec<f64> = x.iter().zip(x0).map(|(a, b)| a - b).collect();
                    t.apply(ops, &d)
                }
                _ => vec![0.0; n],
            };
            let mut corrections = 0;
            let mut rebuilds = 0;
            loop {
                let round = svk_newton::correct(
                    &self.ops,
                    &self.lu,
                    self.svk.tangent.as_ref(),
                    &self.state,
                    (dt, th),
                    Iterate {
                        x: &mut x,
                        remainder,
                        t_dx: &mut t_dx,
                        forces: &mut forces,
                    },
                )?;
                self.solve_s += round.solve_s;
                corrections += round.corrections;
                if let Some(why) = round.failure {
                    let hint = self.svk_solver_hint();
                    return Err(
                        self.diverged(t1, format!("St. Venant–Kirchhoff correction: {why}{hint}"))
                    );
                }
                if round.converged {
                    break;
                }
                if rebuilds == MAX_REBUILDS_PER_STEP {
                    return Err(self.diverged(
                        t1,
                        format!(
                            "St. Venant–Kirchhoff Newton iterations did not converge in \
                             {corrections} corrections (last velocity increment {:.2e} of \
                             the velocity)",
                            round.last_ratio
                        ),
                    ));
                }
                // rebuild the tangent at the current iterate
                let c = Instant::now();
                let u_th = svk_newton::theta_point_displacement(&self.state, &x[..2 * n_v], dt, th);
                let tangent = SvkTangent::at(&self.ops, &u_th, &x[2 * n_v..], dt, th)?;
                self.lu
                    .refactor_with_tangent(&self.ops, dt, th, self.eta_level, Some(&tangent))
                    .map_err(|e| self.tangent_factor_error(t1, e))?;
                self.svk.tangent = Some(tangent);
                self.output.stats.factor_s += c.elapsed().as_secs_f64();
                self.output.stats.factorisations += 1;
                self.output.stats.tangent_factorisations += 1;
                rebuilds += 1;
            }
            self.output.stats.newton_corrections += corrections;
            self.svk.refresh_due = corrections > REFRESH_AFTER_CORRECTIONS;
            let ops = &self.ops;
            for (i, g) in ops.dirichlet_values(t1) {
                x[i] = g;
            }
        }
        let st = &self.state;
        let v1 = &x[..2 * n_v];
        let p1 = &x[2 * n_v..];
        let vth: Vec<f64> = v1
            .iter()
            .zip(&st.v)
            .map(|(a, b)| th * a + (1.0 - th) * b)
            .collect();
        let u1: Vec<f64> = st.u.iter().zip(&vth).map(|(u, v)| u + dt * v).collect();
        let pl1: Vec<f64> = (0..n_p)
            .map(|k| {
                if ops.p_solid[k] {
                    (p1[k] - (1.0 - th) * st.p_level[k]) / th
                } else {
                    0.0
                }
            })
            .collect();
        // energy budget, from the products of the new level
        let next = prod.advance(ops, v1, &u1, dt, th);
        let av = StateProducts::blend(&next.av, &prod.av, th);
        let viscous_j = dt * dot(&vth, &av);
        let dv = StateProducts::blend(&next.dv, &prod.dv, th);
        let damping_j = dt * (eta_l * dot(&vth, &dv) + dot(&vth, &damp_expl));
        let body_work_j = dt * dot(&vth, &body);
        let convection_j = conv.as_ref().map_or(0.0, |c| dt * dot(&vth, c));
        // full momentum residual r = LHS − RHS: zero (to round-off) except at
        // the fixed dofs, so it is evaluated on those rows only
        let dvel: Vec<f64> = v1.iter().zip(&st.v).map(|(a, b)| (a - b) / dt).collect();
        let uth: Vec<f64> =
            st.u.iter()
                .zip(&vth)
                .map(|(u, v)| u + th * dt * v)
                .collect();
        let mut r = vec![0.0; 2 * n_v];
        for (k, &i) in ops.dirichlet.index.iter().enumerate() {
            let (c, a) = (i / n_v, i % n_v);
            let m_dv = ops.mass.row_dot(a, &dvel[c * n_v..(c + 1) * n_v]);
            let bt_p: f64 = self.div_t_fixed[k].iter().map(|&(q, b)| b * p1[q]).sum();
            r[i] = m_dv + av[i] + eta_l * dv[i] - forces[i] + ops.stiff.row_dot(i, &uth) - bt_p;
        }
        let wall_work_j: f64 = dt
            * ops
                .dirichlet
                .index
                .iter()
                .map(|&i| vth[i] * r[i])
                .sum::<f64>();
        let (kinetic0, elastic0) = match self.energy_cache {
            Some((step, k, e)) if step == st.step => (k, e),
            _ => (
                0.5 * dot(&st.v, &prod.mv),
                self.elastic_j(&prod.ku, &st.u, &st.p_level)?,
            ),
        };
        let kinetic_j = 0.5 * dot(v1, &next.mv);
        let elastic_j = self.elastic_j(&next.ku, &u1, &pl1)?;
        let residual_j = (kinetic_j - kinetic0) + (elastic_j - elastic0) + viscous_j + damping_j
            - body_work_j
            + convection_j
            - wall_work_j;
        let rec = EnergyStep {
            t_s: t1,
            kinetic_j,
            elastic_j,
            viscous_j,
            damping_j,
            body_work_j,
            wall_work_j,
            convection_j,
            residual_j,
        };
        // forces on tagged boundaries (fluid traction, reaction form)
        let mut fsamples = Vec::new();
        for fs in &self.force_sets {
            let f = self.fluid_force(fs, &dvel, &vth, conv.is_some().then_some(&v_star[..]), p1)?;
            fsamples.push(ForceSample {
                t_s: t1,
                drag_n_per_m: f[0],
                lift_n_per_m: f[1],
            });
        }
        let new_state = FsiState {
            t_s: t1,
            step: st.step + 1,
            v_prev: st.v.clone(),
            v: v1.to_vec(),
            u: u1,
            p: p1.to_vec(),
            p_level: pl1,
        };
        self.state = new_state;
        self.energy_cache = Some((self.state.step, kinetic_j, elastic_j));
        self.products = Some(next);
        self.last_r = r;
        self.energy_in_j += rec.body_work_j.abs() + rec.wall_work_j.abs();
        let total = kinetic_j + elastic_j;
        let input = self.energy0_j + self.energy_in_j;
        if let Some(why) = energy_growth(total, input, self.params.energy_growth_limit) {
            return Err(self.diverged(t1, why));
        }
        self.output.energy.push(rec);
        for (fh, s) in self.output.forces.iter_mut().zip(fsamples) {
            fh.samples.push(s);
        }
        self.output.stats.steps += 1;
        self.output.stats.refinement_steps = self.lu.refinements();
        self.output.stats.step_s += clock.elapsed().as_secs_f64();
        Ok(rec)
    }

    /// Fluid force on the body (N/m): `F = −Σ_{i ∈ body} r_f,i` with `r_f` the
    /// momentum residual of the fluid triangles only (no inertial body forces).
    fn fluid_force(
        &self,
        fs: &ForceSet,
        dvel: &[f64],
        vth: &[f64],
        v_conv: Option<&[f64]>,
        p: &[f64],
    ) -> Result<[f64; 2], FsiError> {
        let ops = &self.ops;
        let mut f = [0.0; 2];
        for &t in &fs.elems {
            let ElemMaterial::Fluid { rho, mu } = ops.elem[t] else {
                continue;
            };
            let qps = ops.qps(t)?;
            let idx: [usize; 12] = std::array::from_fn(|l| ops.vidx(t, l));
            let dofs = ops.vspace.elem_dofs[t];
            let m = local::mass_p2(&qps, rho);
            let a = local::strain_p2(&qps, mu);
            let b = local::div_p2p1(&qps);
            let pd = ops.pspace.elem_dofs[t].expect("fluid has pressure");
            let conv = v_conv.map(|v| local::convection_p2(&qps, rho, &idx.map(|i| v[i])));
            for l in 0..12 {
                let (c, aa) = (l / 6, l % 6);
                if !fs.on_body[dofs[aa]] {
                    continue;
                }
                let mut r = 0.0;
                for bb in 0..6 {
                    r += m[aa][bb] * dvel[c * ops.n_v + dofs[bb]];
                }
                for k in 0..12 {
                    r += a[l][k] * vth[idx[k]];
                }
                for k in 0..3 {
                    r -= b[k][l] * p[pd[k]];
                }
                if let Some(cv) = &conv {
                    r += cv[l];
                }
                f[c] -= r;
            }
        }
        Ok(f)
    }

    fn diverged(&self, t_s: f64, reason: String) -> FsiError {
        let n_v = self.ops.n_v;
        let v = &self.state.v;
        let worst = (0..n_v)
            .max_by(|&a, &b| {
                let ma = v[a].hypot(v[n_v + a]);
                let mb = v[b].hypot(v[n_v + b]);
                ma.partial_cmp(&mb).unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0);
        let tri = self
            .ops
            .vspace
            .elem_dofs
            .iter()
            .position(|d| d.contains(&worst))
            .unwrap_or(0);
        let region = self.ops.tri_region.get(tri).copied().unwrap_or(0);
        FsiError::Diverged {
            t_s,
            step: self.state.step + 1,
            region: self.region_name(region),
            reason,
        }
    }

    /// A failed factorisation: with an SVK tangent in the matrix, reported
    /// as a divergence with [`svk_solver_hint`](Self::svk_solver_hint).
    fn tangent_factor_error(&self, t1: f64, e: SolveError) -> FsiError {
        if self.params.geometric_nonlinearity {
            let hint = self.svk_solver_hint();
            self.diverged(
                t1,
                format!("factorising the St. Venant–Kirchhoff tangent: {e}{hint}"),
            )
        } else {
            e.into()
        }
    }

    /// Advice for a failed solve with geometric nonlinearity on: the LDLᵀ
    /// back end forces positive pivots on the velocity block, which the
    /// tangent's geometric stiffness can make indefinite once `M/Δt` no
    /// longer dominates.
    fn svk_solver_hint(&self) -> &'static str {
        if matches!(self.lu, StepSolver::Ldlt { .. }) {
            " (the LDLᵀ back end needs the velocity block positive, which the mass term \
             M/Δt gives at small steps; for large or quasi-static steps use \
             linear_solver = \"lu\")"
        } else {
            ""
        }
    }

    fn region_name(&self, r: usize) -> String {
        self.params
            .regions
            .get(r)
            .map_or_else(|| format!("#{r}"), |p| p.region.clone())
    }

    /// Records probes and lens pose at the current time.
    pub fn record(&mut self) {
        let n_v = self.ops.n_v;
        let t = self.state.t_s;
        for &(k, tri, r) in &self.probes {
            let u = interpolate(&self.ops.vspace, &self.state.u, tri, r);
            let v = interpolate(&self.ops.vspace, &self.state.v, tri, r);
            self.output.probes[k].samples.push(ProbeSample {
                t_s: t,
                u_m: u,
                v_m_s: v,
            });
        }
        if let Some(l) = &self.lens {
            self.output
                .lens_pose
                .push(l.pose(&l.fit, &self.state.u, n_v, t));
        }
    }

    /// Vertex fields at the current time.
    pub fn frame(&self) -> FieldFrame {
        let n_v = self.ops.n_v;
        let nv = self.n_vertices;
        let st = &self.state;
        let mut pressure = vec![f64::NAN; nv];
        for (k, &(vtx, g)) in self.ops.pspace.dof_owner.iter().enumerate() {
            if g == 0 || pressure[vtx].is_nan() {
                pressure[vtx] = st.p[k];
            }
        }
        for p in &mut pressure {
            if p.is_nan() {
                *p = 0.0;
            }
        }
        FieldFrame {
            t_s: st.t_s,
            globe_angle_rad: self.params.rotation.angle_rad(st.t_s),
            displacement_m: (0..nv).map(|i| [st.u[i], st.u[n_v + i]]).collect(),
            velocity_m_s: (0..nv).map(|i| [st.v[i], st.v[n_v + i]]).collect(),
            pressure_pa: pressure,
        }
    }

    /// Runs to `time.end_s`, recording outputs every `output_interval_s` and
    /// passing field frames to `sink`.
    pub fn run(
        &mut self,
        control: &dyn RunControl,
        sink: &mut dyn FnMut(&FieldFrame),
    ) -> Result<FsiOutput, FsiError> {
        let clock = Instant::now();
        let tp = &self.params.time;
        let n_steps = ((tp.end_s - self.state.t_s) / tp.dt_s).round().max(0.0) as usize;
        let every = ((tp.output_interval_s / tp.dt_s).round() as usize).max(1);
        if self.state.step == 0 {
            self.record();
            sink(&self.frame());
        }
        for k in 1..=n_steps {
            self.step()?;
            if self.state.step.is_multiple_of(every) || k == n_steps {
                self.record();
                sink(&self.frame());
            }
            control.progress(k as f64 / n_steps as f64, self.state.t_s);
            if control.cancelled() {
                return Err(FsiError::Cancelled {
                    t_s: self.state.t_s,
                    step: self.state.step,
                });
            }
        }
        self.output.stats.total_s += clock.elapsed().as_secs_f64();
        Ok(self.output.clone())
    }

    /// Factorises once at the damping level `eta_pa_s` and keeps that
    /// matrix for the whole run: the remainder `(C(t) − η_k) D v^n` is
    /// explicit. Stable for `η_k ≥ max C(t)` (the remainder is then
    /// non-positive, see [`step`](Self::step)); an error otherwise.
    pub fn fix_damping_level(&mut self, eta_pa_s: f64) -> Result<(), FsiError> {
        let c_max = self.params.damping.as_ref().map_or(0.0, |d| d.c_max_pa_s());
        if !(eta_pa_s >= c_max) || !eta_pa_s.is_finite() {
            return Err(super::params::ParamError::OutOfRange {
                field: "fixed damping level (Pa·s)".into(),
                value: eta_pa_s,
                allowed: "finite and ≥ the largest damping control point",
            }
            .into());
        }
        let c = Instant::now();
        let (dt, th) = (self.params.time.dt_s, self.params.time.theta);
        self.lu.refactor(&self.ops, dt, th, eta_pa_s)?;
        self.output.stats.factor_s += c.elapsed().as_secs_f64();
        self.output.stats.factorisations += 1;
        self.eta_level = eta_pa_s;
        self.fixed_level = true;
        Ok(())
    }

    /// Wall time spent so far in the triangular solves of the steps (s).
    pub fn solve_time_s(&self) -> f64 {
        self.solve_s
    }

    /// Iterative-refinement steps the LDLᵀ solves needed so far.
    pub fn refinement_steps(&self) -> usize {
        self.lu.refinements()
    }

    /// Sets an extra body force (counted as body work in the energy budget).
    pub fn set_extra_load(&mut self, load: ExtraLoad) {
        self.extra_load = Some(load);
    }

    /// Momentum residual of the last step (nonzero at fixed dofs only).
    pub fn last_residual(&self) -> &[f64] {
        &self.last_r
    }
}

/// Rows of `Bᵀ` at the fixed velocity dofs: `(pressure dof, value)` per
/// entry of `ops.dirichlet.index`.
fn fixed_rows_of_transpose(ops: &Operators) -> Vec<Vec<(usize, f64)>> {
    let mut slot = vec![usize::MAX; 2 * ops.n_v];
    for (k, &i) in ops.dirichlet.index.iter().enumerate() {
        slot[i] = k;
    }
    let mut rows = vec![Vec::new(); ops.dirichlet.index.len()];
    for q in 0..ops.n_p {
        for e in ops.div.row_ptr[q]..ops.div.row_ptr[q + 1] {
            let k = slot[ops.div.col[e]];
            if k != usize::MAX {
                rows[k].push((q, ops.div.val[e]));
            }
        }
    }
    rows
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
