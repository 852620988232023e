//! The θ-scheme on the reduced system — step for step the scheme of the
//! full solver ([`crate::fsi::solver`]), on r×r dense operators.

use std::time::Instant;

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use super::super::error::FsiError;
use super::super::locate::FitMoments;
use super::super::output::{
    EnergyFlow, EnergyStep, FieldFrame, FsiOutput, LensPose, ProbeSample, RunControl,
};
use super::super::run_loop::{PollAt, StepPlan, run_steps};
use super::ReducedSolver;
use super::error::ReducedError;
use super::project::ReducedOperators;

/// Cholesky factor of `I/Δt + θ(A_r + η D_r) + θ²Δt K_r` (symmetric
/// positive definite: M_r = I and the rest is positive semi-definite).
pub(super) fn step_matrix(
    ops: &ReducedOperators,
    dt_s: f64,
    theta: f64,
    eta_pa_s: f64,
) -> Result<Cholesky<f64, Dyn>, FsiError> {
    let r = ops.a.nrows();
    let s = DMatrix::<f64>::identity(r, r) / dt_s
        + theta * (&ops.a + eta_pa_s * &ops.d)
        + (theta * theta * dt_s) * &ops.k;
    s.cholesky().ok_or_else(|| {
        ReducedError::StepMatrixIndefinite {
            level_pa_s: eta_pa_s,
        }
        .into()
    })
}

impl ReducedSolver {
    /// The damping level the step matrix carries for `C(t^{n+θ}) = eta`,
    /// after refactorising when the band moved (both steppers): `eta`
    /// itself with the exact damping ([`Self::with_exact_damping`]).
    pub(super) fn matrix_level(&mut self, eta: f64, dt: f64, th: f64) -> Result<f64, FsiError> {
        if self.modal.is_some() {
            return Ok(eta);
        }
        if self.band.follow(eta) {
            let c = Instant::now();
            self.step_factor = step_matrix(&self.ops, dt, th, self.band.level_pa_s)?;
            self.output.stats.factor_s += c.elapsed().as_secs_f64();
            self.output.stats.factorisations += 1;
        }
        Ok(self.band.level_pa_s)
    }

    /// Advances one step Δt.
    pub fn step(&mut self) -> Result<EnergyStep, FsiError> {
        let clock = Instant::now();
        let (dt, th) = (self.params.time.dt_s, self.params.time.theta);
        let st = &self.state;
        let (t0, t1) = (st.t_s, st.t_s + dt);
        let tth = t0 + th * dt;
        let omega = self.params.rotation.omega_rad_s(tth);
        let means = self.params.rotation.step_means(t0, t1);
        let b_star = if st.step == 0 {
            st.b.clone()
        } else {
            &st.b + th * (&st.b - &st.b_prev)
        };
        let eta = self.params.damping.as_ref().map_or(0.0, |d| d.c_pa_s(tth));
        let eta_l = self.matrix_level(eta, dt, th)?;
        let ops = &self.ops;
        let st = &self.state;
        let mut forces =
            means.alpha_rad_s2 * &ops.f_alpha + means.omega_sq_rad2_s2 * &ops.f_centrifugal;
        if omega != 0.0 {
            forces += omega * (&ops.g * &b_star);
        }
        let body = forces.clone();
        let db = &ops.d * &st.b;
        let damp_expl = if eta != eta_l {
            (eta - eta_l) * &db
        } else {
            DVector::zeros(st.b.len())
        };
        forces -= &damp_expl;
        let w = &st.a + (th * (1.0 - th) * dt) * &st.b;
        let rhs = &st.b / dt - (1.0 - th) * (&ops.a * &st.b + eta_l * &db) - &ops.k * &w + &forces;
        let b1 = match &self.modal {
            Some(modal) => {
                let (mut b1, mut scratch) = (rhs, DVector::zeros(st.b.len()));
                modal.solve(eta, &mut b1, &mut scratch);
                b1
            }
            None => self.step_factor.solve(&rhs),
        };
        if b1.iter().any(|x| !x.is_finite()) {
            return Err(self.diverged(t1, "NaN or infinity in the reduced solution".into()));
        }
        let bth = th * &b1 + (1.0 - th) * &st.b;
        let a1 = &st.a + dt * &bth;
        let kinetic0 = 0.5 * st.b.dot(&st.b);
        let elastic0 = 0.5 * st.a.dot(&(&ops.k * &st.a));
        let kinetic_j = 0.5 * b1.dot(&b1);
        let elastic_j = 0.5 * a1.dot(&(&ops.k * &a1));
        let viscous_j = dt * bth.dot(&(&ops.a * &bth));
        let damping_j = dt * (eta_l * bth.dot(&(&ops.d * &bth)) + bth.dot(&damp_expl));
        let body_work_j = dt * bth.dot(&body);
        // the same flows as the full solver's core (no walls or convection
        // in the reduced model; no term with a load is projected)
        let flows = vec![
            EnergyFlow::dissipated("viscous_j", viscous_j),
            EnergyFlow::dissipated("damping_j", damping_j),
            EnergyFlow::supplied("body_work_j", body_work_j),
            EnergyFlow::supplied("wall_work_j", 0.0),
            EnergyFlow::dissipated("convection_j", 0.0),
        ];
        let rec = EnergyStep::close(t1, (kinetic_j, elastic_j), (kinetic0, elastic0), flows);
        let next_step = st.step + 1;
        self.state.b_prev = std::mem::replace(&mut self.state.b, b1);
        self.state.a = a1;
        self.state.t_s = t1;
        self.state.step = next_step;
        self.energy_in_j += body_work_j.abs();
        let total = kinetic_j + elastic_j;
        let input = self.energy0_j + self.energy_in_j;
        if let Some(why) =
            super::super::solver::energy_growth(total, input, self.params.energy_growth_limit)
        {
            return Err(self.diverged(t1, why));
        }
        self.output.energy.push(rec.clone());
        self.output.stats.steps += 1;
        self.output.stats.step_s += clock.elapsed().as_secs_f64();
        Ok(rec)
    }

    pub(super) fn diverged(&self, t_s: f64, reason: String) -> FsiError {
        FsiError::Diverged {
            t_s,
            step: self.state.step + 1,
            region: "(reduced model: no region)".into(),
            reason,
        }
    }

    /// Records probes and lens pose at the current time.
    pub fn record(&mut self) {
        let t = self.state.t_s;
        for (k, rows) in &self.probes {
            let u = rows * &self.state.a;
            let v = rows * &self.state.b;
            self.output.probes[*k].samples.push(ProbeSample {
                t_s: t,
                u_m: [u[0], u[1]],
                v_m_s: [v[0], v[1]],
            });
        }
        if let Some(l) = &self.lens {
            let m = &l.moments * &self.state.a;
            let moments = FitMoments::from_array([m[0], m[1], m[2], m[3]]);
            let (phi, d) = l.rest.motion(&moments, l.setup.pivot);
            let pose: LensPose = l.setup.pose_of_motion(phi, d, t);
            self.output.lens_pose.push(pose);
        }
    }

    /// Vertex fields at the current time (fluid pressure not
    /// reconstructed: 0; see the module doc).
    pub fn frame(&self) -> FieldFrame {
        let nv = self.vertex_pressure.nrows();
        let u = &self.vertex_rows * &self.state.a;
        let v = &self.vertex_rows * &self.state.b;
        let p = &self.vertex_pressure * &self.state.a;
        FieldFrame {
            t_s: self.state.t_s,
            globe_angle_rad: self.params.rotation.angle_rad(self.state.t_s),
            displacement_m: (0..nv).map(|i| [u[i], u[nv + i]]).collect(),
            velocity_m_s: (0..nv).map(|i| [v[i], v[nv + i]]).collect(),
            pressure_pa: p.iter().copied().collect(),
        }
    }

    /// Runs to `time.end_s`, recording outputs every `output_interval_s`;
    /// field frames are made only when `sink` is given.
    pub fn run(
        &mut self,
        control: &dyn RunControl,
        mut sink: Option<&mut dyn FnMut(&FieldFrame)>,
    ) -> Result<FsiOutput, FsiError> {
        let clock = Instant::now();
        let plan = StepPlan::new(&self.params.time, self.state.t_s);
        if self.state.step == 0 {
            self.record();
            if let Some(s) = sink.as_mut() {
                s(&self.frame());
            }
        }
        run_steps(
            self,
            plan,
            control,
            PollAt::EveryStep,
            |s| s.step().map(drop),
            |s| {
                s.record();
                if let Some(sink) = sink.as_mut() {
                    sink(&s.frame());
                }
                Ok(())
            },
            |s| (s.state.t_s, s.state.step),
        )?;
        self.output.stats.total_s += clock.elapsed().as_secs_f64();
        Ok(self.output.clone())
    }
}
