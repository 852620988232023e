//! # Reduced-order model of the linear FSI run (rational Krylov, Galerkin)
//!
//! With convection and geometric nonlinearity off, the discrete model of
//! [`super`] is linear, its operators are fixed, and time enters only
//! through four scalars: the damping level C(t), α(t) and ω²(t) (Euler
//! and centrifugal loads on two fixed load vectors) and ω(t) (Coriolis).
//! Its response to those loads lives, to high accuracy, in a subspace of
//! a few hundred dimensions. This module builds that subspace from the
//! solver's own step factorisation and runs the **same θ-scheme** on the
//! projected system — every step is then a few dense r×r products
//! instead of two sparse triangular sweeps over the factor.
//!
//! ## Basis
//!
//! First-order form of the semi-discrete system, state `x = (u, v)`:
//! `E ẋ = 𝒜 x + b(t)` with `E = diag(I, M)`,
//! `𝒜 = [[0, I], [−(K + K_vol), −(A + η D)]]` on the discretely
//! divergence-free velocities (`K_vol = B_sᵀ P_s⁻¹ B_s`, the condensed
//! mixed solid pressure). At the real shift `s₀ = 1/(θΔt)` the shifted
//! operator `(s₀E − 𝒜)` reduces to the step matrix itself,
//! `s₀M + A + ηD + (K + K_vol)/s₀ = S(Δt, θ, η)/θ`, so the rational Krylov
//! sequence `x_{k+1} = (s₀E − 𝒜)⁻¹ E x_k`, `x₀ = (s₀E − 𝒜)⁻¹ (0, f)` costs
//! one triangular solve per vector with the factorisation the solver
//! already has ([`basis::krylov_velocities`]; Arnoldi-orthonormalised). A
//! real shift matches the moments of the transfer function about `s₀`,
//! which is what time-domain (Laguerre-type) reduction uses: the disc
//! `|s − s₀| < s₀` reaches every stable pole's neighbourhood on the
//! frequency axis as the sequence grows.
//!
//! One sequence per load vector (Euler, centrifugal) and per damping level
//! (by default C_min … C_max, one level per factor 10 — the damping enters
//! the reduced model exactly as `η D_r`, but the subspace must contain the
//! responses at every level), with the Coriolis coupling of the run's
//! largest ω in the shifted operator
//! ([`ReducedOptions::coriolis_sequences`]).
//! The velocity parts of all sequences span the basis (the displacement
//! parts lie in the same span: `u_{k+1} = θΔt (u_k + v_{k+1})`); one
//! M-orthonormal basis `V` of their union is made by a truncated Gram
//! eigen-decomposition and one Cholesky pass ([`basis::m_orthonormal`]).
//! Every basis vector comes from a step solve with homogeneous fluid
//! constraint rows, so `B_f V = 0`: the fluid pressure drops out of the
//! projection, and the solid pressure is condensed exactly
//! ([`project`]).
//!
//! ## Cost of the build
//!
//! The sequences of the two loads at one level advance in lockstep, so
//! each step of both is one paired sweep over the factor
//! ([`crate::fem::ldlt_sweep::SupernodalSweeps::solve_pair`]); the levels
//! are shared among worker threads, each on its own copy of the factor
//! ([`sequences`]; [`ReducedOptions::threads`]); the dense products and
//! the two halves of the projection use the same threads. The full
//! model's factorisation is dropped before the dense work. Measured
//! figures (porcine coarse: 1.8 s for the whole reduced run on two
//! cores, against 27 s for the full one) are in BENCHMARKS.md.
//!
//! ## Reduced system and time scheme
//!
//! `v = V b`, `u = V a`:
//!
//! ```text
//! ḃ + (A_r + η(t) D_r) b + K_r a = ᾱ f_α + ω²‾ f_c + ω G_r b,   ȧ = b
//! ```
//!
//! stepped exactly as the full solver steps (θ-method, damping level in
//! the same tolerance band with the explicit remainder `(C − η_k) D_r bⁿ`,
//! Coriolis at the extrapolated `b*`, step means of α and ω²), so the
//! reduced run differs from the full one only by the projection error.
//! [`ReducedSolver::with_exact_damping`] (the fast parametric model's
//! choice) instead keeps the damping implicit at `C(t^{n+θ})` in every
//! step through one eigen-decomposition ([`modal_damping`]).
//! The energy budget is the projected one and closes to round-off at
//! θ = ½; the wall work is zero (the rotating wall is at rest in the eye
//! frame; nonzero prescribed velocities are refused).
//!
//! ## Outputs
//!
//! Lens pose (the same rigid fit, on the lens vertices reconstructed from
//! their rows of `V`), probe histories, energy budget and, when a sink
//! asks for them, vertex fields (displacement, velocity; pressure only in
//! the solids — **the fluid pressure is not reconstructed and reads 0**).
//!
//! ## Scope (refused with [`FsiError::Reduced`] otherwise)
//!
//! Linear runs only: convection, geometric nonlinearity, extra loads,
//! nonzero prescribed velocities and a nonzero initial rotation rate are
//! refused, as are force boundaries (their drag and lift need the fluid
//! pressure). Accuracy against the full run is measured, not assumed: see
//! the tests and BENCHMARKS.md ("Reduced-order model").

mod basis;
mod dense;
mod divergence;
pub mod error;
mod kernels;
mod lean;
#[cfg(test)]
mod lean_tests;
mod modal_damping;
mod parallel;
pub mod parametric;
#[cfg(test)]
pub(crate) mod parametric_tests;
mod project;
mod sequences;
mod stepper;
#[cfg(test)]
pub(crate) mod tests;
pub mod truncation;

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use crate::mesh::TriMesh;

use super::damping_band::DampingBand;
use super::error::FsiError;
use super::locate::{FitRest, interpolate};
use super::output::{FsiOutput, ProbeHistory, RunStats};
use super::params::FsiParams;
use super::solver::FsiSolver;
use super::step_solver::StepSolver;
use super::terms::ReducedSupport;
use error::ReducedError;
use project::ReducedOperators;

/// How the reduced basis is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedOptions {
    /// Arnoldi states per (load vector, damping level) sequence.
    pub states_per_sequence: usize,
    /// Damping levels (Pa·s) at which sequences are built; empty: C_min …
    /// C_max of the run, one level per factor 10 (both ends included; 0
    /// without damping).
    pub damping_levels_pa_s: Vec<f64>,
    /// Build the sequences with the Coriolis coupling of the run's largest
    /// rotation rate ω̂ in the shifted operator (`−ω̂G` beside `S/θ`)
    /// instead of at ω = 0. Measured: at ω = 0 alone the decentration error
    /// stalls at 4–5 % on the toy eye; on the porcine scene the ω̂
    /// sequences alone did as well as ω = 0 and ω̂ together (1.9 / 2.1 /
    /// 1.5 % against 1.8 / 1.4 / 1.4 %, dec / tilt / eq. 4) at half the
    /// vectors.
    pub coriolis_sequences: bool,
    /// The Krylov shifts `s₀ = 1/(θ·K·Δt)` as multiples `K` of the run's
    /// time step, one block of sequences per shift. `K = 1` reuses the
    /// run's own factorisation; every other `K` costs a factorisation and
    /// puts the shift nearer the frequencies of the response. Moment
    /// matching about a real shift converges fast only near it: on the
    /// porcine scene `K = 1` (s₀ = 10⁴ s⁻¹) did not converge at all (80–270 %
    /// history error); with the lens mode at 60 Hz (zonules 950 kPa)
    /// `K = 12` (s₀ ≈ 830 s⁻¹ ≈ 2.2 ω) was best (0.45 %; 48: 2.7 %), with
    /// the softer zonules of the gap study (45 kPa, ≈ 13 Hz) `K = 48`
    /// (0.85 %; 12: 7.7 %); both shifts at half the states each were worse
    /// than the right one alone (950 kPa: 3.5 %). Hence
    /// [`adapt_shift`](Self::adapt_shift).
    pub shift_steps: Vec<f64>,
    /// With a lens pose and a rotation: run the model once, read the lens
    /// ringing frequency ω after the stop from the decentration's zero
    /// crossings (an overdamped one: its decay rate 1/τ), and rebuild at
    /// the single shift `s₀ = 2.3 ω` when the
    /// first shift is off by more than a factor 2 (the ratio measured best
    /// at 950 and 45 kPa, see above). The pilot run costs ≈ 0.1 s; the
    /// rebuild, when it happens, a second basis.
    pub adapt_shift: bool,
    /// Singular values of the union of sequences below this fraction of the
    /// largest are dropped.
    pub rel_tol: f64,
    /// Worker threads of the build: the sequences of the damping levels
    /// (each extra worker holds a copy of the shifted step matrix's factor
    /// while it runs), the dense products and the two halves of the
    /// projection. 0: the machine's parallelism, but the sequences on one
    /// thread when the factor has more than 40 M entries (memory). The
    /// basis is the same for any count. Set 1 when the caller already runs
    /// one model per core.
    pub threads: usize,
}

impl Default for ReducedOptions {
    fn default() -> Self {
        Self {
            states_per_sequence: 24,
            coriolis_sequences: true,
            shift_steps: vec![12.0],
            adapt_shift: true,
            damping_levels_pa_s: Vec::new(),
            rel_tol: 1e-7,
            threads: 0,
        }
    }
}

/// Lens pose read from the reduced coordinates: the rigid fit reads four
/// linear moments of the lens displacements ([`FitMoments`]), so they are
/// applied to the basis once and each output costs 4 r products.
#[derive(Clone)]
struct ReducedLens {
    setup: super::solver::LensSetup,
    rest: FitRest,
    /// The fit's moments of each basis vector (4 × r).
    moments: DMatrix<f64>,
}

/// State of the reduced system.
#[derive(Clone, Debug)]
struct ReducedState {
    t_s: f64,
    step: usize,
    /// Velocity coordinates `b` (`v = V b`).
    b: DVector<f64>,
    b_prev: DVector<f64>,
    /// Displacement coordinates `a` (`u = V a`).
    a: DVector<f64>,
}

impl ReducedState {
    /// At rest at t = 0 in `r` coordinates.
    fn at_rest(r: usize) -> Self {
        Self {
            t_s: 0.0,
            step: 0,
            b: DVector::zeros(r),
            b_prev: DVector::zeros(r),
            a: DVector::zeros(r),
        }
    }
}

/// A reduced-order run of a linear FSI scene (see the module doc).
#[derive(Clone)]
pub struct ReducedSolver {
    params: FsiParams,
    ops: ReducedOperators,
    /// Cholesky factor of the reduced step matrix at `band`'s level.
    step_factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    band: DampingBand,
    /// `Some`: the damping is implicit at `C(t^{n+θ})` in every step
    /// through this decomposition, and `band` and `step_factor` are not
    /// used ([`Self::with_exact_damping`]).
    modal: Option<modal_damping::ModalStepSolve>,
    state: ReducedState,
    lens: Option<ReducedLens>,
    /// `(probe index, rows of V interpolated at the probe: 2 × r)`.
    probes: Vec<(usize, DMatrix<f64>)>,
    /// Rows of `V` at the vertices, `[x (n_vertices), y (n_vertices)]` × r,
    /// for field frames.
    vertex_rows: DMatrix<f64>,
    /// Solid pressure per vertex per basis vector (n_vertices × r).
    vertex_pressure: DMatrix<f64>,
    output: FsiOutput,
    energy0_j: f64,
    energy_in_j: f64,
    build_times: BuildTimes,
    /// The state of the build, for [`Self::reset`].
    band0: DampingBand,
    step_factor0: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    factorisations0: usize,
    factor_s0: f64,
}

/// The shift per ringing frequency of [`ReducedOptions::adapt_shift`]
/// (`s₀ = 2.3 ω`: measured best at 2.2 ω and 2.5 ω on the porcine scene
/// with zonules of 950 and 45 kPa).
const SHIFT_PER_RINGING: f64 = 2.3;

/// The ringing angular frequency of the decentration after `t_stop`, from
/// its crossings of the final level (mean of the last fifth); with fewer
/// than 3 crossings (no ringing) the decay rate 1/τ from the largest
/// deviation to 1/e of it; `None` when neither can be read.
fn ringing_rad_s(pose: &[super::output::LensPose], t_stop: f64) -> Option<f64> {
    let after: Vec<(f64, f64)> = pose
        .iter()
        .filter(|p| p.t_s > t_stop)
        .map(|p| (p.t_s, p.dec_mm))
        .collect();
    if after.len() < 10 {
        return None;
    }
    let tail = &after[after.len() * 4 / 5..];
    let level = tail.iter().map(|p| p.1).sum::<f64>() / tail.len() as f64;
    let mut crossings = Vec::new();
    for w in after.windows(2) {
        let (a, b) = (w[0].1 - level, w[1].1 - level);
        if a != 0.0 && a.signum() != b.signum() {
            crossings.push(w[0].0 + (w[1].0 - w[0].0) * a / (a - b));
        }
    }
    if crossings.len() >= 3 {
        let span = crossings[crossings.len() - 1] - crossings[0];
        return (span > 0.0).then(|| std::f64::consts::PI * (crossings.len() - 1) as f64 / span);
    }
    // no ringing (overdamped): the rate 1/τ of the decay from the largest
    // deviation after the stop to 1/e of it
    let (k_max, d_max) = after
        .iter()
        .enumerate()
        .map(|(k, p)| (k, (p.1 - level).abs()))
        .fold((0, 0.0), |m, x| if x.1 > m.1 { x } else { m });
    if !(d_max > 0.0) {
        return None;
    }
    let t_max = after[k_max].0;
    after[k_max..]
        .iter()
        .find(|p| (p.1 - level).abs() < d_max / std::f64::consts::E)
        .map(|p| p.0 - t_max)
        .filter(|&tau| tau > 0.0)
        .map(|tau| 1.0 / tau)
}

/// Where the basis build spent its wall time (s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildTimes {
    /// The full model's assembly and first factorisation (at the shifted
    /// step), before the basis build proper; 0 when built
    /// [`from_full`](ReducedSolver::from_full).
    pub setup_s: f64,
    /// The extra factorisations (shifted step matrix, damping levels).
    pub factor_s: f64,
    /// Krylov solves and Arnoldi orthogonalisation.
    pub krylov_s: f64,
    /// Fluid-divergence projection of the raw vectors.
    pub divergence_s: f64,
    /// M-orthonormalisation of their union.
    pub orthonormal_s: f64,
    /// Galerkin projection of the operators.
    pub project_s: f64,
    /// Krylov vectors before deflation.
    pub raw_vectors: usize,
    /// The shifts used (multiples of Δt).
    pub shift_steps: Vec<f64>,
    /// Build time of a pilot model discarded by the shift adaptation (s).
    pub pilot_s: f64,
    /// Lens ringing frequency the adaptation read (Hz; 0 if none).
    pub pilot_ringing_hz: f64,
    /// Worker threads the Krylov sequences ran on (with more than one,
    /// `factor_s` is the slowest worker's factorisation time).
    pub threads: usize,
}

impl ReducedSolver {
    /// Assembles the full model, factorises its step matrix at the shifted
    /// time step only (the run's own step matrix is never needed), builds
    /// the basis and projects; the full factorisation is dropped afterwards.
    pub fn new(mesh: &TriMesh, params: FsiParams, opts: &ReducedOptions) -> Result<Self, FsiError> {
        check_options(opts)?;
        let first = Self::new_at_shifts(mesh, params.clone(), opts)?;
        if !opts.adapt_shift || params.lens.is_none() {
            return Ok(first);
        }
        let mut pilot = first;
        let Some((omega, adapted_shift)) = pilot.read_adapted_shift(&params, opts)? else {
            return Ok(pilot.reset());
        };
        if let Some(shift) = adapted_shift {
            let pilot_s = pilot.output.stats.basis_s + pilot.output.stats.factor_s;
            drop(pilot); // before the second basis (memory)
            let adapted = ReducedOptions {
                shift_steps: vec![shift],
                adapt_shift: false,
                ..opts.clone()
            };
            let mut again = Self::new_at_shifts(mesh, params, &adapted)?;
            again.build_times.pilot_s = pilot_s;
            again.build_times.pilot_ringing_hz = omega / std::f64::consts::TAU;
            return Ok(again);
        }
        let mut kept = pilot.reset();
        kept.build_times.pilot_ringing_hz = omega / std::f64::consts::TAU;
        Ok(kept)
    }

    /// The shift adaptation's reading of a model built at `opts`' shifts:
    /// the run's lens ringing ω (rad/s) and, when the shift
    /// `1/(θ·2.3·ω·Δt)` it wants is more than 2× from the one built at
    /// (a single shift only), that shift in steps; `None` when no ringing
    /// can be read. Runs `self` (reset it before reuse).
    fn read_adapted_shift(
        &mut self,
        params: &FsiParams,
        opts: &ReducedOptions,
    ) -> Result<Option<(f64, Option<f64>)>, FsiError> {
        let t_stop = params.rotation.end_s();
        let pose = self.run(&super::output::NoControl, None)?.lens_pose;
        let Some(omega) = ringing_rad_s(&pose, t_stop) else {
            return Ok(None);
        };
        let (dt, th) = (params.time.dt_s, params.time.theta);
        let wanted = 1.0 / (th * SHIFT_PER_RINGING * omega * dt);
        let k0 = opts.shift_steps[0];
        let adapt = opts.shift_steps.len() == 1 && (wanted / k0 > 2.0 || k0 / wanted > 2.0);
        Ok(Some((omega, adapt.then(|| wanted.round().max(1.0)))))
    }

    /// The shift (in steps) that [`ReducedSolver::new`] would build the
    /// model of `params` at, read from one pilot build at `opts`' shifts
    /// without the second build; with the pilot's build time (s) and the
    /// ringing frequency it read (Hz; 0 if none).
    pub fn adapted_shift_steps(
        mesh: &TriMesh,
        params: &FsiParams,
        opts: &ReducedOptions,
    ) -> Result<(f64, f64, f64), FsiError> {
        check_options(opts)?;
        let clock = Instant::now();
        let mut pilot = Self::new_at_shifts(mesh, params.clone(), opts)?;
        let k0 = opts.shift_steps[0];
        if !opts.adapt_shift || params.lens.is_none() {
            return Ok((k0, clock.elapsed().as_secs_f64(), 0.0));
        }
        let reading = pilot.read_adapted_shift(params, opts)?;
        let pilot_s = clock.elapsed().as_secs_f64();
        Ok(match reading {
            None => (k0, pilot_s, 0.0),
            Some((omega, shift)) => (shift.unwrap_or(k0), pilot_s, omega / std::f64::consts::TAU),
        })
    }

    /// The build at the option's shifts, no adaptation.
    fn new_at_shifts(
        mesh: &TriMesh,
        params: FsiParams,
        opts: &ReducedOptions,
    ) -> Result<Self, FsiError> {
        let mut shifted = params.clone();
        shifted.time.dt_s = opts.shift_steps[0] * params.time.dt_s;
        // the full solver only assembles and factorises here: its own time
        // span must merely be valid at the shifted step
        shifted.time.output_interval_s = shifted.time.output_interval_s.max(shifted.time.dt_s);
        shifted.time.end_s = shifted.time.end_s.max(shifted.time.dt_s);
        // factorised at the first level of the sequences straight away
        // (the run's own starting level is set from `params` in `build`)
        let levels = damping_levels(&params, opts)?;
        let clock = Instant::now();
        let full = match levels.first() {
            Some(&first) => FsiSolver::new_at_level(mesh, shifted, first)?,
            None => FsiSolver::new(mesh, shifted)?,
        };
        let setup_s = clock.elapsed().as_secs_f64();
        let mut built = Self::build(full, params, opts, Vec::new())?;
        built.build_times.setup_s = setup_s;
        Ok(built)
    }

    /// The same model with the damping implicit at `C(t^{n+θ})` in every
    /// step (no tolerance band, no explicit remainder): its trace is a
    /// smooth function of the damping control points, which a fit needs
    /// ([`modal_damping`]). A scene with a fixed factorisation level
    /// (`single_factorisation`) keeps its band: it asked for that split.
    pub fn with_exact_damping(mut self) -> Result<Self, FsiError> {
        let fixed = self
            .params
            .damping
            .as_ref()
            .is_none_or(|d| d.fixed_level_pa_s.is_some());
        if !fixed {
            let (dt, th) = (self.params.time.dt_s, self.params.time.theta);
            let c = Instant::now();
            self.modal = Some(modal_damping::ModalStepSolve::new(&self.ops, dt, th)?);
            self.output.stats.factor_s += c.elapsed().as_secs_f64();
            self.output.stats.factorisations += 1;
        }
        Ok(self)
    }

    /// Back to t = 0 with empty histories (the build's statistics kept).
    fn reset(mut self) -> Self {
        let r = self.state.b.len();
        self.state = ReducedState::at_rest(r);
        self.band = self.band0;
        self.step_factor = self.step_factor0.clone();
        let stats = RunStats {
            steps: 0,
            step_s: 0.0,
            total_s: 0.0,
            factorisations: self.factorisations0,
            factor_s: self.factor_s0,
            ..self.output.stats.clone()
        };
        for p in &mut self.output.probes {
            p.samples.clear();
        }
        self.output = FsiOutput {
            probes: std::mem::take(&mut self.output.probes),
            stats,
            ..Default::default()
        };
        self.energy_in_j = 0.0;
        self
    }

    /// Builds the reduced model from a freshly made full solver (at step
    /// 0), reusing its operators (and its factorisation when the shift is
    /// one step).
    pub fn from_full(full: FsiSolver, opts: &ReducedOptions) -> Result<Self, FsiError> {
        let params = full.params.clone();
        Self::build(full, params, opts, Vec::new())
    }

    /// As [`from_full`](Self::from_full), with `extra` velocity vectors
    /// added to the basis (e.g. snapshots of a full run, for tests).
    #[cfg(test)]
    pub(crate) fn from_full_with(
        full: FsiSolver,
        opts: &ReducedOptions,
        extra: Vec<Vec<f64>>,
    ) -> Result<Self, FsiError> {
        let params = full.params.clone();
        Self::build(full, params, opts, extra)
    }

    /// The build: `full` holds the operators and a factorisation of its own
    /// `params.time.dt_s`; `params` is the run to reduce (same model).
    fn build(
        mut full: FsiSolver,
        params: FsiParams,
        opts: &ReducedOptions,
        extra: Vec<Vec<f64>>,
    ) -> Result<Self, FsiError> {
        check_scope(&full)?;
        check_options(opts)?;
        let clock = Instant::now();
        let levels = damping_levels(&params, opts)?;
        let mut krylov = krylov_vectors(&mut full, &params, opts, &levels)?;
        krylov.vectors.extend(extra);
        Self::from_vectors(full, params, opts, krylov, clock).map(|(rom, _)| rom)
    }

    /// The build's second half: the union of `krylov`'s vectors projected
    /// onto the fluid's divergence-free space, M-orthonormalised, and the
    /// operators of `full` projected onto it. Also returns the basis `V`.
    fn from_vectors(
        full: FsiSolver,
        params: FsiParams,
        opts: &ReducedOptions,
        krylov: KrylovVectors,
        clock: Instant,
    ) -> Result<(Self, DMatrix<f64>), FsiError> {
        let (dt, th) = (params.time.dt_s, params.time.theta);
        let band0 = DampingBand::initial(&params);
        let n_v = full.ops.n_v;
        let KrylovVectors {
            mut vectors,
            factor_s,
            factorisations,
            threads_used,
        } = krylov;
        // the full model's factorisations are done with: dropped before
        // the dense basis work (memory: 0.26 GB of factor values on the
        // paper preset)
        let FsiSolver {
            ops: full_ops,
            lens: full_lens,
            probes: full_probes,
            n_vertices: full_n_vertices,
            output: full_output,
            lu,
            ..
        } = full;
        drop(lu);
        let krylov_s = clock.elapsed().as_secs_f64() - factor_s;
        let projector = divergence::DivergenceProjector::new(&full_ops)?;
        projector.project_all(&mut vectors)?;
        let divergence_s = clock.elapsed().as_secs_f64() - factor_s - krylov_s;
        let raw_vectors = vectors.len();
        let threads = sequences::thread_count(opts.threads);
        let (v, mv) = basis::m_orthonormal(&full_ops, vectors, opts.rel_tol, threads)?;
        let orthonormal_s = clock.elapsed().as_secs_f64() - factor_s - krylov_s - divergence_s;
        let ops = ReducedOperators::project(&full_ops, &v, &mv, threads)?;
        let project_s =
            clock.elapsed().as_secs_f64() - factor_s - krylov_s - divergence_s - orthonormal_s;
        let build_times = BuildTimes {
            factor_s,
            krylov_s,
            divergence_s,
            orthonormal_s,
            project_s,
            raw_vectors,
            shift_steps: opts.shift_steps.clone(),
            pilot_s: 0.0,
            pilot_ringing_hz: 0.0,
            threads: threads_used,
            setup_s: 0.0,
        };
        let r = v.ncols();
        let lens = full_lens.map(|setup| {
            let mut moments = DMatrix::<f64>::zeros(4, r);
            for j in 0..r {
                let m = setup.fit.moments(v.column(j).as_slice(), n_v).to_array();
                for (k, mk) in m.into_iter().enumerate() {
                    moments[(k, j)] = mk;
                }
            }
            ReducedLens {
                rest: setup.fit.rest(),
                setup,
                moments,
            }
        });
        let probes = full_probes
            .iter()
            .map(|&(k, tri, rr)| {
                let mut rows = DMatrix::<f64>::zeros(2, r);
                for j in 0..r {
                    let val = interpolate(&full_ops.vspace, v.column(j).as_slice(), tri, rr);
                    rows[(0, j)] = val[0];
                    rows[(1, j)] = val[1];
                }
                (k, rows)
            })
            .collect();
        let nv = full_n_vertices;
        let mut vertex_rows = DMatrix::<f64>::zeros(2 * nv, r);
        for i in 0..nv {
            for j in 0..r {
                vertex_rows[(i, j)] = v[(i, j)];
                vertex_rows[(nv + i, j)] = v[(n_v + i, j)];
            }
        }
        let mut vertex_pressure = DMatrix::<f64>::zeros(nv, r);
        let mut owner = vec![None; nv];
        for (k, &(vtx, g)) in full_ops.pspace.dof_owner.iter().enumerate() {
            // as the full solver's frames: a fluid dof wins the vertex
            if g == 0 || owner[vtx].is_none() {
                owner[vtx] = Some((k, g));
            }
        }
        for (vtx, o) in owner.iter().enumerate() {
            if let Some((k, g)) = *o
                && g != 0
            {
                for j in 0..r {
                    vertex_pressure[(vtx, j)] = ops.solid_pressure[(k, j)];
                }
            }
        }
        let step_factor = stepper::step_matrix(&ops, dt, th, band0.level_pa_s)?;
        let step_factor_copy = step_factor.clone();
        let factorisations_total = full_output.stats.factorisations + factorisations;
        let factor_s_total = full_output.stats.factor_s + factor_s;
        let stats = RunStats {
            n_unknowns: full_ops.n(),
            n_velocity_dofs: 2 * n_v,
            n_pressure_dofs: full_ops.n_p,
            factor_entries: full_output.stats.factor_entries,
            factorisations: factorisations_total,
            assemble_s: full_output.stats.assemble_s,
            factor_s: factor_s_total,
            reduced_dimension: r,
            basis_s: clock.elapsed().as_secs_f64() - factor_s,
            ..Default::default()
        };
        let output = FsiOutput {
            probes: full_output
                .probes
                .iter()
                .map(|p| ProbeHistory {
                    samples: Vec::new(),
                    ..p.clone()
                })
                .collect(),
            stats,
            ..Default::default()
        };
        let rom = Self {
            params,
            ops,
            step_factor,
            band: band0,
            modal: None,
            state: ReducedState::at_rest(r),
            lens,
            probes,
            vertex_rows,
            vertex_pressure,
            output,
            energy0_j: 0.0,
            energy_in_j: 0.0,
            build_times,
            band0,
            step_factor0: step_factor_copy,
            factorisations0: factorisations_total,
            factor_s0: factor_s_total,
        };
        Ok((rom, v))
    }

    /// Everything recorded so far (also after a cancel or a divergence).
    pub fn output(&self) -> &FsiOutput {
        &self.output
    }

    /// Counters and timings so far (the build's factorisations and basis
    /// time included).
    pub fn output_stats(&self) -> &RunStats {
        &self.output.stats
    }

    /// Where the basis build spent its time.
    pub fn build_times(&self) -> BuildTimes {
        self.build_times.clone()
    }

    /// Dimension of the reduced model.
    pub fn dimension(&self) -> usize {
        self.state.b.len()
    }

    /// Largest |B_f V| over the fluid constraint rows relative to the
    /// largest |B V| (should be round-off: the basis is divergence-free in
    /// the fluid).
    pub fn fluid_divergence_rel(&self) -> f64 {
        self.ops.fluid_divergence_rel
    }
}

/// The raw Krylov vectors of one model and what making them cost.
struct KrylovVectors {
    vectors: Vec<Vec<f64>>,
    factor_s: f64,
    factorisations: usize,
    threads_used: usize,
}

/// The build's first half: one rational Krylov block per shift
/// `s₀ = 1/(θ Δt_shift)` of `opts`, each with a sequence per load (Euler,
/// centrifugal) and damping level; `full` arrives factorised at its own
/// step (the first shift when built by `ReducedSolver::new`) and leaves
/// factorised at the last shift and level.
fn krylov_vectors(
    full: &mut FsiSolver,
    params: &FsiParams,
    opts: &ReducedOptions,
    levels: &[f64],
) -> Result<KrylovVectors, FsiError> {
    let (dt, th) = (params.time.dt_s, params.time.theta);
    let omega_max = rotation_rate_max(params);
    let omegas: Vec<f64> = if opts.coriolis_sequences && omega_max > 0.0 {
        vec![omega_max]
    } else {
        vec![0.0]
    };
    let n_v = full.ops.n_v;
    let mut loads = [vec![0.0; 2 * n_v], vec![0.0; 2 * n_v]];
    for i in 0..n_v {
        loads[0][i] = full.ops.gy[i];
        loads[0][n_v + i] = -full.ops.gx[i];
        loads[1][i] = full.ops.gx[i];
        loads[1][n_v + i] = full.ops.gy[i];
    }
    let loads: Vec<&[f64]> = loads.iter().map(|f| f.as_slice()).collect();
    let mut vectors = Vec::new();
    let mut factorisations = 0;
    let mut factor_s = 0.0;
    let mut threads_used = 1;
    let mut current_dt = full.params.time.dt_s;
    for &steps in &opts.shift_steps {
        let shift_dt = steps * dt;
        if shift_dt != current_dt {
            let c = Instant::now();
            // the previous factor is dropped first (memory)
            full.lu = StepSolver::factor(
                &full.ops,
                full.params.linear_solver,
                shift_dt,
                th,
                full.band.level_pa_s,
            )?;
            factor_s += c.elapsed().as_secs_f64();
            factorisations += 1;
            current_dt = shift_dt;
        }
        let problem = sequences::ShiftedProblem {
            ops: &full.ops,
            kind: full.params.linear_solver,
            shift_dt_s: shift_dt,
            theta: th,
            loads: &loads,
            omegas: &omegas,
            states_per_sequence: opts.states_per_sequence,
        };
        let workers = sequences::worker_count(opts.threads, levels.len(), full.lu.factor_entries());
        let done = sequences::at_levels(
            &problem,
            &mut full.lu,
            &mut full.band.level_pa_s,
            levels,
            workers,
        )?;
        vectors.extend(done.vectors);
        factor_s += done.factor_s;
        factorisations += done.factorisations;
        threads_used = threads_used.max(done.workers);
    }
    Ok(KrylovVectors {
        vectors,
        factor_s,
        factorisations,
        threads_used,
    })
}

fn check_options(opts: &ReducedOptions) -> Result<(), FsiError> {
    if opts.states_per_sequence == 0
        || !(opts.rel_tol > 0.0 && opts.rel_tol < 1.0)
        || opts.shift_steps.is_empty()
        || opts
            .shift_steps
            .iter()
            .any(|k| !(*k > 0.0 && k.is_finite()))
    {
        return Err(ReducedError::BadOptions {
            states_per_sequence: opts.states_per_sequence,
            rel_tol: opts.rel_tol,
            shift_steps: opts.shift_steps.clone(),
        }
        .into());
    }
    Ok(())
}

/// Refuses what the reduced model does not represent.
fn check_scope(full: &FsiSolver) -> Result<(), FsiError> {
    let p = &full.params;
    let refuse = |what: &'static str| Err(ReducedError::OutOfScope { what }.into());
    if full.state.step != 0 {
        return refuse("the full solver has already stepped");
    }
    if p.convection {
        return refuse("convection is nonlinear");
    }
    if p.geometric_nonlinearity {
        return refuse("geometric nonlinearity is nonlinear");
    }
    if full.extra_load.is_some() {
        return refuse("extra body loads are not projected");
    }
    for term in full.terms() {
        if let ReducedSupport::Refused(why) = term.reduced_support() {
            return refuse(why);
        }
    }
    if !p.force_boundaries.is_empty() {
        return refuse("boundary forces need the fluid pressure, which is not reconstructed");
    }
    if full.ops.dirichlet.amp.iter().any(|&a| a != 0.0) {
        return refuse("nonzero prescribed velocities (inflow, moving wall) are not projected");
    }
    if p.rotation.omega_rad_s(0.0) != 0.0 {
        return refuse("the rotation must start from rest (ω(0) = 0)");
    }
    Ok(())
}

/// The damping levels of the basis sequences.
fn damping_levels(params: &FsiParams, opts: &ReducedOptions) -> Result<Vec<f64>, FsiError> {
    if !opts.damping_levels_pa_s.is_empty() {
        if let Some(bad) = opts
            .damping_levels_pa_s
            .iter()
            .find(|&&c| !(c >= 0.0 && c.is_finite()))
        {
            return Err(ReducedError::BadDampingLevel { level_pa_s: *bad }.into());
        }
        return Ok(opts.damping_levels_pa_s.clone());
    }
    let Some(d) = params.damping.as_ref() else {
        return Ok(vec![0.0]);
    };
    let (dt, end) = (params.time.dt_s, params.time.end_s);
    let n = ((end / dt).ceil() as usize).max(1);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for k in 0..=n {
        let c = d.c_pa_s((k as f64 * dt).min(end));
        lo = lo.min(c);
        hi = hi.max(c);
    }
    // C_min … C_max, one level per factor 10: measured on the porcine scene
    // (coarse, 24 states, shift 12 Δt), the ends alone (5, 400 Pa·s) gave
    // 1.9 / 2.1 / 1.5 % (dec / tilt / eq. 4), three levels (5, 45, 400)
    // 0.6 / 0.2 / 0.8 %
    Ok(levels_between(lo, hi))
}

/// Damping levels from `lo` to `hi` (Pa·s), one per factor 10, both ends
/// included (`lo` at least 10⁻³ `hi`); `[0]` without damping.
fn levels_between(lo: f64, hi: f64) -> Vec<f64> {
    if !(hi > 0.0) {
        return vec![0.0];
    }
    let lo = lo.max(1e-3 * hi);
    let intervals = ((hi / lo).log10().ceil() as usize).max(1);
    (0..=intervals)
        .map(|k| lo * (hi / lo).powf(k as f64 / intervals as f64))
        .collect()
}

/// The largest |ω| of the run's rotation (sampled at every step).
fn rotation_rate_max(params: &FsiParams) -> f64 {
    let (dt, end) = (params.time.dt_s, params.time.end_s);
    let n = ((end / dt).ceil() as usize).max(1);
    (0..=n)
        .map(|k| params.rotation.omega_rad_s((k as f64 * dt).min(end)).abs())
        .fold(0.0, f64::max)
}
