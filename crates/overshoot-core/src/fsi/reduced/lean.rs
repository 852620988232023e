//! The lean run of the reduced θ-scheme: the same scheme as
//! [`super::stepper`], step for step, for callers that need only the lens
//! pose and probe histories (a fit's evaluations).
//!
//! What it leaves out, and why that keeps the numbers:
//!
//! * no energy record per step: the kinetic and elastic energies are
//!   computed at the output steps only, for the same divergence guard
//!   (`energy_growth`) against the same accumulated body work (the work
//!   of the Euler, centrifugal and Coriolis loads, an `O(r)` dot product
//!   per step);
//! * no allocation per step: every vector lives in [`Workspace`];
//! * the products the scheme needs are formed once: `A_r b`, `D_r b` (used
//!   both by the implicit part and the explicit damping remainder),
//!   `K_r w` and, while the globe turns, `G_r b*` — four `r × r` products
//!   and one Cholesky solve per step instead of the nine of the recorded
//!   step, through [`super::kernels`] (vectorised, AVX2 + FMA when the
//!   processor has them).
//!
//! The two runs agree to round-off (tested in `lean_tests`); the recorded
//! run stays the reference, with its energy budget.

use nalgebra::DVector;

use super::super::error::FsiError;
use super::super::output::{FsiOutput, RunControl};
use super::super::run_loop::{PollAt, StepPlan, run_steps};
use super::ReducedSolver;
use super::kernels::{cholesky_solve, matvec};

/// What a lean run calls after every step: `(step, a, b)`.
pub type StepObserver<'a> = dyn FnMut(usize, &DVector<f64>, &DVector<f64>) + 'a;

/// The vectors of one lean run (length r each).
struct Workspace {
    b_star: DVector<f64>,
    ab: DVector<f64>,
    db: DVector<f64>,
    w: DVector<f64>,
    kw: DVector<f64>,
    force: DVector<f64>,
    gb: DVector<f64>,
    rhs: DVector<f64>,
    ka: DVector<f64>,
    modal: DVector<f64>,
}

impl Workspace {
    fn new(r: usize) -> Self {
        let z = || DVector::zeros(r);
        Self {
            b_star: z(),
            ab: z(),
            db: z(),
            w: z(),
            kw: z(),
            force: z(),
            gb: z(),
            rhs: z(),
            ka: z(),
            modal: z(),
        }
    }
}

impl ReducedSolver {
    /// Runs to `time.end_s` as [`run`](Self::run) does without a sink, but
    /// leaner (see the module doc): the output has the lens pose and probe
    /// histories and the run statistics, and **no energy records**.
    pub fn run_lean(&mut self, control: &dyn RunControl) -> Result<FsiOutput, FsiError> {
        self.run_lean_observed(control, &mut |_, _, _| {})
    }

    /// As [`run_lean`](Self::run_lean), calling `observe(step, a, b)` with
    /// the reduced displacement and velocity coordinates after every step
    /// (the fast model's training snapshots).
    pub fn run_lean_observed(
        &mut self,
        control: &dyn RunControl,
        observe: &mut StepObserver,
    ) -> Result<FsiOutput, FsiError> {
        let clock = std::time::Instant::now();
        let (dt, th) = (self.params.time.dt_s, self.params.time.theta);
        let plan = StepPlan::new(&self.params.time, self.state.t_s);
        // beside the solver (the loop borrows `self`), shared by both closures
        let ws = std::cell::RefCell::new(Workspace::new(self.state.b.len()));
        if self.state.step == 0 {
            self.record();
        }
        run_steps(
            self,
            plan,
            control,
            PollAt::OutputSteps,
            |s| {
                s.lean_step(&mut ws.borrow_mut(), dt, th)?;
                observe(s.state.step, &s.state.a, &s.state.b);
                Ok(())
            },
            |s| {
                s.lean_energy_check(&mut ws.borrow_mut())?;
                s.record();
                Ok(())
            },
            |s| (s.state.t_s, s.state.step),
        )?;
        self.output.stats.total_s += clock.elapsed().as_secs_f64();
        self.output.stats.step_s += clock.elapsed().as_secs_f64();
        Ok(self.output.clone())
    }

    /// One step of the scheme of [`step`](Self::step), into the workspace.
    fn lean_step(&mut self, ws: &mut Workspace, dt: f64, th: f64) -> Result<(), FsiError> {
        let t0 = self.state.t_s;
        let t1 = t0 + dt;
        let tth = t0 + th * dt;
        let omega = self.params.rotation.omega_rad_s(tth);
        let means = self.params.rotation.step_means(t0, t1);
        let eta = self.params.damping.as_ref().map_or(0.0, |d| d.c_pa_s(tth));
        let eta_l = self.matrix_level(eta, dt, th)?;
        let ops = &self.ops;
        let st = &mut self.state;
        // b* = b + θ (b − b_prev), b at the first step
        ws.b_star.copy_from(&st.b);
        if st.step > 0 {
            ws.b_star.axpy(th, &st.b, 1.0);
            ws.b_star.axpy(-th, &st.b_prev, 1.0);
        }
        // body loads: ᾱ f_α + ω²‾ f_c + ω G b*
        ws.force.copy_from(&ops.f_alpha);
        ws.force *= means.alpha_rad_s2;
        ws.force
            .axpy(means.omega_sq_rad2_s2, &ops.f_centrifugal, 1.0);
        if omega != 0.0 {
            matvec(&ops.g, &ws.b_star, &mut ws.gb);
            ws.force.axpy(omega, &ws.gb, 1.0);
        }
        matvec(&ops.a, &st.b, &mut ws.ab);
        matvec(&ops.d, &st.b, &mut ws.db);
        ws.w.copy_from(&st.a);
        ws.w.axpy(th * (1.0 - th) * dt, &st.b, 1.0);
        matvec(&ops.k, &ws.w, &mut ws.kw);
        // rhs = b/Δt − (1−θ)(A b + η_l D b) − K w + f − (η − η_l) D b
        ws.rhs.copy_from(&st.b);
        ws.rhs /= dt;
        ws.rhs.axpy(-(1.0 - th), &ws.ab, 1.0);
        ws.rhs
            .axpy(-((1.0 - th) * eta_l + (eta - eta_l)), &ws.db, 1.0);
        ws.rhs.axpy(-1.0, &ws.kw, 1.0);
        ws.rhs.axpy(1.0, &ws.force, 1.0);
        match &self.modal {
            Some(modal) => modal.solve(eta, &mut ws.rhs, &mut ws.modal),
            None => cholesky_solve(self.step_factor.l_dirty(), &mut ws.rhs),
        }
        if ws.rhs.iter().any(|x| !x.is_finite()) {
            return Err(self.diverged(t1, "NaN or infinity in the reduced solution".into()));
        }
        let st = &mut self.state;
        // b_θ = θ b¹ + (1−θ) b (into w), a¹ = a + Δt b_θ
        ws.w.copy_from(&ws.rhs);
        ws.w *= th;
        ws.w.axpy(1.0 - th, &st.b, 1.0);
        st.a.axpy(dt, &ws.w, 1.0);
        self.energy_in_j += (dt * ws.w.dot(&ws.force)).abs();
        std::mem::swap(&mut st.b_prev, &mut st.b);
        std::mem::swap(&mut st.b, &mut ws.rhs);
        st.t_s = t1;
        st.step += 1;
        self.output.stats.steps += 1;
        Ok(())
    }

    /// The divergence guard of the recorded step, at an output step.
    fn lean_energy_check(&self, ws: &mut Workspace) -> Result<(), FsiError> {
        let st = &self.state;
        matvec(&self.ops.k, &st.a, &mut ws.ka);
        let total = 0.5 * st.b.dot(&st.b) + 0.5 * st.a.dot(&ws.ka);
        let input = self.energy0_j + self.energy_in_j;
        match super::super::solver::energy_growth(total, input, self.params.energy_growth_limit) {
            Some(why) => Err(self.diverged(st.t_s, why)),
            None => Ok(()),
        }
    }
}
