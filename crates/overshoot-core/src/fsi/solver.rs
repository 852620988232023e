//! The monolithic time stepper (θ-scheme) — see the module doc of
//! [`fsi`](super) for the equations. One solver instance per thread; no
//! globals.

use std::time::Instant;

use crate::fem::SolveError;
use crate::fem::local;
use crate::fem::space::P2Space;
use crate::mesh::TriMesh;

use super::damping_band::DampingBand;
use super::error::FsiError;
use super::locate::{RigidFit, interpolate, locate};
use super::nonlinear::svk_energy_remainder;
use super::operators::{ElemMaterial, Operators};
use super::output::{
    FieldFrame, ForceHistory, FsiOutput, LensPose, ProbeHistory, ProbeSample, RunControl, RunStats,
};
use super::params::FsiParams;
use super::run_loop::{PollAt, StepPlan, run_steps};
use super::terms::{FsiTerm, LoadContext, TermEnergy, active_terms};

mod step;
use super::products::StateProducts;
use super::step_solver::StepSolver;
use super::svk_newton::SvkNewton;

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
    /// The matrix's damping level and how it follows `C(t)`.
    pub(super) band: DampingBand,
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
    /// The active model terms ([`super::terms`]), attached to `ops`.
    terms: Vec<Box<dyn FsiTerm>>,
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
        let mut band = DampingBand::initial(&params);
        if let Some(level) = eta_override {
            band.level_pa_s = level;
        }
        let clock = Instant::now();
        let lu = StepSolver::factor(
            &ops,
            params.linear_solver,
            params.time.dt_s,
            params.time.theta,
            band.level_pa_s,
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
            band,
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
            energy_cache: None,
            products: None,
            solve_s: 0.0,
            div_t_fixed: Vec::new(),
            svk: SvkNewton::default(),
            terms: Vec::new(),
            params,
            ops,
        };
        solver.energy0_j = solver.kinetic_j(&solver.state.v);
        solver.div_t_fixed = fixed_rows_of_transpose(&solver.ops);
        solver.terms = active_terms(mesh, &solver.params);
        for term in &mut solver.terms {
            term.attach(&solver.ops);
        }
        Ok(solver)
    }

    /// The active model terms, in registry order.
    pub fn terms(&self) -> &[Box<dyn FsiTerm>] {
        &self.terms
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

    /// The load vector (velocity dofs) of every active term that has one at
    /// the θ-point `t_theta_s`, with the name of its energy flow.
    fn term_loads(&self, t_theta_s: f64) -> Result<Vec<(&'static str, Vec<f64>)>, FsiError> {
        if self.terms.is_empty() {
            return Ok(Vec::new());
        }
        let ctx = LoadContext {
            ops: &self.ops,
            t_theta_s,
            frame_angle_rad: self.params.rotation.angle_rad(t_theta_s),
        };
        let mut loads = Vec::new();
        for term in &self.terms {
            let mut load = vec![0.0; 2 * self.ops.n_v];
            if term.add_load(&ctx, &mut load) {
                let TermEnergy::Supplied(name) = term.energy() else {
                    return Err(FsiError::TermWithoutFlow { term: term.name() });
                };
                loads.push((name, load));
            }
        }
        Ok(loads)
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
        let plan = StepPlan::new(&self.params.time, self.state.t_s);
        if self.state.step == 0 {
            self.record();
            sink(&self.frame());
        }
        run_steps(
            self,
            plan,
            control,
            PollAt::EveryStep,
            |s| s.step().map(drop),
            |s| {
                s.record();
                sink(&s.frame());
                Ok(())
            },
            |s| (s.state.t_s, s.state.step),
        )?;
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
        self.band.fix_at(eta_pa_s);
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
