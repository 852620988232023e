//! [`FsiSolver::step`] by named stages, in the order one step runs them:
//!
//! 1. **predict** — the extrapolated velocity `v* = v + θ(v − v_prev)`, the
//!    SVK θ-point displacement `u* = u + θΔt v*`, the current state's
//!    operator products;
//! 2. **update the factor** — the damping band
//!    ([`super::super::damping_band::DampingBand`]) and the
//!    SVK tangent refresh; refactorise when either asks;
//! 3. **loads** — the rotating frame's Euler, centrifugal and Coriolis
//!    loads, an extra load, each model term's load ([`super::super::terms`]),
//!    the SVK remainder, convection and the explicit damping remainder;
//! 4. **right-hand side** of the θ-scheme (with the Newton form of the
//!    first solve under SVK);
//! 5. **solve** with the factorised step matrix;
//! 6. **Newton corrections** (SVK only, [`svk_newton`]);
//! 7. **advance** to the new level (`v¹`, `p¹`, `u¹`, the level pressure);
//! 8. **energy budget** of the step (core flows, then the terms' flows);
//! 9. **boundary forces** on the tagged boundaries;
//! 10. **commit** the new state, with the divergence guard.

use std::time::Instant;

use crate::fem::SolveError;

use super::super::error::FsiError;
use super::super::nonlinear::{SvkRemainder, SvkTangent, svk_remainder_forces};
use super::super::operators::ElemMaterial;
use super::super::output::{EnergyFlow, EnergyStep, FlowKind, ForceSample};
use super::super::products::StateProducts;
use super::super::svk_newton::{self, Iterate, MAX_REBUILDS_PER_STEP, REFRESH_AFTER_CORRECTIONS};
use super::{FsiSolver, FsiState, dot, energy_growth};
use crate::fem::local;

/// The step's times and scheme constants.
#[derive(Clone, Copy)]
struct StepTimes {
    dt: f64,
    th: f64,
    t0: f64,
    /// The θ-point.
    tth: f64,
    t1: f64,
}

/// Stage 1's output.
struct Prediction {
    v_star: Vec<f64>,
    /// Empty without SVK.
    u_star: Vec<f64>,
    prod: StateProducts,
}

/// Stage 3's output: the loads of the momentum equation.
struct StepLoads {
    /// `F_body + F_Coriolis + term loads − N − (η − η_l) D v*` (velocity
    /// dofs); the Newton corrections update its SVK part.
    forces: Vec<f64>,
    /// The frame's and the extra loads (the body work).
    body: Vec<f64>,
    /// Each loading term's vector with its energy flow's name.
    term_loads: Vec<(&'static str, Vec<f64>)>,
    /// The SVK remainder at the predicted θ-point (SVK only).
    svk_remainder: Option<SvkRemainder>,
    /// Convection at `v*` (when on).
    convection: Option<Vec<f64>>,
    /// `(η − η_l) D v*`, the explicit damping remainder.
    damping_explicit: Vec<f64>,
}

/// Stage 7's output: the new time level.
struct NewLevel {
    x: Vec<f64>,
    /// `θ v¹ + (1 − θ) v`.
    v_theta: Vec<f64>,
    u1: Vec<f64>,
    p_level1: Vec<f64>,
    next: StateProducts,
}

impl FsiSolver {
    /// Advances one step Δt (the stages are in the module doc).
    pub fn step(&mut self) -> Result<EnergyStep, FsiError> {
        let clock = Instant::now();
        let (dt, th) = (self.params.time.dt_s, self.params.time.theta);
        let t0 = self.state.t_s;
        let times = StepTimes {
            dt,
            th,
            t0,
            tth: t0 + th * dt,
            t1: t0 + dt,
        };
        let pred = self.predict(times);
        let eta = self
            .params
            .damping
            .as_ref()
            .map_or(0.0, |d| d.c_pa_s(times.tth));
        self.update_factor(eta, &pred, times)?;
        let mut loads = self.loads(&pred, eta, times)?;
        let (rhs, x_pred) = self.right_hand_side(&pred, &loads, times);
        let mut x = self.solve_first(rhs, times.t1)?;
        if loads.svk_remainder.is_some() {
            self.newton_corrections(&mut x, x_pred.as_deref(), &mut loads, times)?;
        }
        let level = self.advance(x, &pred, times);
        let (rec, residual) = self.energy_budget(&pred, &loads, &level, times)?;
        let samples = self.boundary_forces(&pred, &loads, &level, times)?;
        self.commit(level, rec, residual, samples, clock, times.t1)
    }

    /// Stage 1: `v*`, `u*` and the current state's products.
    fn predict(&mut self, times: StepTimes) -> Prediction {
        let StepTimes { dt, th, .. } = times;
        let st = &self.state;
        let v_star: Vec<f64> = if st.step == 0 {
            st.v.clone()
        } else {
            st.v.iter()
                .zip(&st.v_prev)
                .map(|(a, b)| a + th * (a - b))
                .collect()
        };
        let prod = match self.products.take() {
            Some(p) if p.step == self.state.step => p,
            _ => StateProducts::of_state(&self.ops, &self.state),
        };
        // SVK: the predicted θ-point x⁰ = (v⁰, p), u_θ(v⁰) = u + θΔt v*
        let u_star: Vec<f64> = if self.params.geometric_nonlinearity {
            self.state
                .u
                .iter()
                .zip(&v_star)
                .map(|(u, v)| u + th * dt * v)
                .collect()
        } else {
            Vec::new()
        };
        Prediction {
            v_star,
            u_star,
            prod,
        }
    }

    /// Stage 2: refactorise when `C(t) = eta` leaves the damping band or
    /// the SVK tangent is due for a refresh.
    fn update_factor(
        &mut self,
        eta: f64,
        pred: &Prediction,
        times: StepTimes,
    ) -> Result<(), FsiError> {
        let StepTimes { dt, th, t1, .. } = times;
        let svk_on = self.params.geometric_nonlinearity;
        // keep η_k ≥ C(t): the explicit remainder (C − η_k) D v^n is then
        // non-positive, which keeps the IMEX split stable for stiff modes
        // (a positive explicit part makes Crank–Nicolson unstable).
        let level_moved = self.band.follow(eta);
        if !((svk_on && self.svk.refresh_due) || level_moved) {
            return Ok(());
        }
        let c = Instant::now();
        if svk_on {
            self.svk.tangent = Some(SvkTangent::at(
                &self.ops,
                &pred.u_star,
                &self.state.p,
                dt,
                th,
            )?);
            self.svk.refresh_due = false;
            self.output.stats.tangent_factorisations += 1;
        }
        let refactored = self.lu.refactor_with_tangent(
            &self.ops,
            dt,
            th,
            self.band.level_pa_s,
            self.svk.tangent.as_ref(),
        );
        if let Err(e) = refactored {
            return Err(self.tangent_factor_error(t1, e));
        }
        self.output.stats.factor_s += c.elapsed().as_secs_f64();
        self.output.stats.factorisations += 1;
        Ok(())
    }

    /// Stage 3: every load of the momentum equation at the θ-point.
    fn loads(&self, pred: &Prediction, eta: f64, times: StepTimes) -> Result<StepLoads, FsiError> {
        let StepTimes {
            th, t0, tth, t1, ..
        } = times;
        let ops = &self.ops;
        let st = &self.state;
        let n_v = ops.n_v;
        let prod = &pred.prod;
        // Euler and centrifugal loads from the step means of α and ω² (exact
        // impulse across the trapezoid's kinks, see `RotationProfile::step_means`)
        let omega = self.params.rotation.omega_rad_s(tth);
        let means = self.params.rotation.step_means(t0, t1);
        let (alpha, omega_sq) = (means.alpha_rad_s2, means.omega_sq_rad2_s2);
        let mut forces = vec![0.0; 2 * n_v];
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
        // the active terms' loads, each kept for its own energy flow
        let term_loads = self.term_loads(tth)?;
        for (_, load) in &term_loads {
            for (f, l) in forces.iter_mut().zip(load) {
                *f += l;
            }
        }
        // St. Venant–Kirchhoff remainder, first at the extrapolated θ-point
        // with the last θ-point pressure (see `nonlinear`)
        let svk_remainder = if self.params.geometric_nonlinearity {
            let nl = svk_remainder_forces(ops, &pred.u_star, &st.p)?;
            for (f, n) in forces.iter_mut().zip(&nl.force) {
                *f -= n;
            }
            Some(nl)
        } else {
            None
        };
        let convection = if self.params.convection {
            Some(self.convection(&pred.v_star)?)
        } else {
            None
        };
        if let Some(c) = &convection {
            for (f, ci) in forces.iter_mut().zip(c) {
                *f -= ci;
            }
        }
        let eta_l = self.band.level_pa_s;
        let damping_explicit: Vec<f64> = if eta != eta_l {
            prod.dv.iter().map(|d| (eta - eta_l) * d).collect()
        } else {
            vec![0.0; 2 * n_v]
        };
        if eta != eta_l {
            for (f, d) in forces.iter_mut().zip(&damping_explicit) {
                *f -= d;
            }
        }
        Ok(StepLoads {
            forces,
            body,
            term_loads,
            svk_remainder,
            convection,
            damping_explicit,
        })
    }

    /// Stage 4: `M v/Δt − (1−θ)(A + η_l D) v − K w + forces` with
    /// `K w = K u + θ(1−θ)Δt K v`, the solid constraint rows, the prescribed
    /// values; under SVK the Newton form `J x¹ = b + g(x⁰) + T x⁰` and the
    /// predicted `x⁰`.
    fn right_hand_side(
        &self,
        pred: &Prediction,
        loads: &StepLoads,
        times: StepTimes,
    ) -> (Vec<f64>, Option<Vec<f64>>) {
        let StepTimes { dt, th, t1, .. } = times;
        let ops = &self.ops;
        let st = &self.state;
        let (n_v, n_p, n) = (ops.n_v, ops.n_p, ops.n());
        let prod = &pred.prod;
        let eta_l = self.band.level_pa_s;
        let w_coef = th * (1.0 - th) * dt;
        let mut rhs = vec![0.0; n];
        for i in 0..2 * n_v {
            rhs[i] = prod.mv[i] / dt
                - (1.0 - th) * (prod.av[i] + eta_l * prod.dv[i])
                - (prod.ku[i] + w_coef * prod.kv[i])
                + loads.forces[i];
        }
        for k in 0..n_p {
            let svk = loads
                .svk_remainder
                .as_ref()
                .map_or(0.0, |nl| nl.constraint[k]);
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
        let svk_on = self.params.geometric_nonlinearity;
        let x_pred: Option<Vec<f64>> = self.svk.tangent.as_ref().filter(|_| svk_on).map(|t| {
            let mut x0: Vec<f64> = (0..2 * n_v)
                .map(|i| (pred.v_star[i] - (1.0 - th) * st.v[i]) / th)
                .collect();
            x0.extend_from_slice(&st.p);
            for (r, tx) in rhs.iter_mut().zip(t.apply(ops, &x0)) {
                *r += tx;
            }
            x0
        });
        (rhs, x_pred)
    }

    /// Stage 5: the solve with the factorised step matrix; the prescribed
    /// values set exactly afterwards (pivoting leaves round-off there).
    fn solve_first(&mut self, rhs: Vec<f64>, t1: f64) -> Result<Vec<f64>, FsiError> {
        let mut x = rhs;
        let solve_clock = Instant::now();
        let solved = self.lu.solve_in_place(&mut x);
        self.solve_s += solve_clock.elapsed().as_secs_f64();
        if let Err(e) = solved {
            return Err(match e {
                SolveError::NonFinite => {
                    self.diverged(t1, "NaN or infinity in the solution".into())
                }
                other if self.params.geometric_nonlinearity => {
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
        for (i, g) in self.ops.dirichlet_values(t1) {
            x[i] = g;
        }
        Ok(x)
    }

    /// Stage 6 (SVK): Newton corrections at the new θ-point, rebuilding the
    /// tangent when they stall (see [`svk_newton`]).
    fn newton_corrections(
        &mut self,
        x: &mut Vec<f64>,
        x_pred: Option<&[f64]>,
        loads: &mut StepLoads,
        times: StepTimes,
    ) -> Result<(), FsiError> {
        let StepTimes { dt, th, t1, .. } = times;
        let n = self.ops.n();
        let n_v = self.ops.n_v;
        let Some(remainder) = loads.svk_remainder.as_mut() else {
            return Ok(());
        };
        let mut t_dx = match (&self.svk.tangent, x_pred) {
            (Some(t), Some(x0)) => {
                let d: Vec<f64> = x.iter().zip(x0).map(|(a, b)| a - b).collect();
                t.apply(&self.ops, &d)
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
                    x,
                    remainder,
                    t_dx: &mut t_dx,
                    forces: &mut loads.forces,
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
                .refactor_with_tangent(&self.ops, dt, th, self.band.level_pa_s, Some(&tangent))
                .map_err(|e| self.tangent_factor_error(t1, e))?;
            self.svk.tangent = Some(tangent);
            self.output.stats.factor_s += c.elapsed().as_secs_f64();
            self.output.stats.factorisations += 1;
            self.output.stats.tangent_factorisations += 1;
            rebuilds += 1;
        }
        self.output.stats.newton_corrections += corrections;
        self.svk.refresh_due = corrections > REFRESH_AFTER_CORRECTIONS;
        for (i, g) in self.ops.dirichlet_values(t1) {
            x[i] = g;
        }
        Ok(())
    }

    /// Stage 7: the θ-point velocity, `u¹ = u + Δt v_θ`, the level pressure
    /// of the solids and the new level's products.
    fn advance(&self, x: Vec<f64>, pred: &Prediction, times: StepTimes) -> NewLevel {
        let StepTimes { dt, th, .. } = times;
        let ops = &self.ops;
        let st = &self.state;
        let (n_v, n_p) = (ops.n_v, ops.n_p);
        let v1 = &x[..2 * n_v];
        let p1 = &x[2 * n_v..];
        let v_theta: Vec<f64> = v1
            .iter()
            .zip(&st.v)
            .map(|(a, b)| th * a + (1.0 - th) * b)
            .collect();
        let u1: Vec<f64> = st.u.iter().zip(&v_theta).map(|(u, v)| u + dt * v).collect();
        let p_level1: Vec<f64> = (0..n_p)
            .map(|k| {
                if ops.p_solid[k] {
                    (p1[k] - (1.0 - th) * st.p_level[k]) / th
                } else {
                    0.0
                }
            })
            .collect();
        let next = pred.prod.advance(ops, v1, &u1, dt, th);
        NewLevel {
            x,
            v_theta,
            u1,
            p_level1,
            next,
        }
    }

    /// Stage 8: the step's energy budget and the momentum residual at the
    /// fixed dofs (zero elsewhere to round-off), whose work is the walls'.
    fn energy_budget(
        &self,
        pred: &Prediction,
        loads: &StepLoads,
        level: &NewLevel,
        times: StepTimes,
    ) -> Result<(EnergyStep, Vec<f64>), FsiError> {
        let StepTimes { dt, th, t1, .. } = times;
        let ops = &self.ops;
        let st = &self.state;
        let n_v = ops.n_v;
        let (prod, next, vth) = (&pred.prod, &level.next, &level.v_theta);
        let v1 = &level.x[..2 * n_v];
        let p1 = &level.x[2 * n_v..];
        let eta_l = self.band.level_pa_s;
        let av = StateProducts::blend(&next.av, &prod.av, th);
        let viscous_j = dt * dot(vth, &av);
        let dv = StateProducts::blend(&next.dv, &prod.dv, th);
        let damping_j = dt * (eta_l * dot(vth, &dv) + dot(vth, &loads.damping_explicit));
        let body_work_j = dt * dot(vth, &loads.body);
        let convection_j = loads.convection.as_ref().map_or(0.0, |c| dt * dot(vth, c));
        let dvel = self.acceleration(v1, dt);
        let uth: Vec<f64> = st.u.iter().zip(vth).map(|(u, v)| u + th * dt * v).collect();
        let mut r = vec![0.0; 2 * n_v];
        for (k, &i) in ops.dirichlet.index.iter().enumerate() {
            let (c, a) = (i / n_v, i % n_v);
            let m_dv = ops.mass.row_dot(a, &dvel[c * n_v..(c + 1) * n_v]);
            let bt_p: f64 = self.div_t_fixed[k].iter().map(|&(q, b)| b * p1[q]).sum();
            r[i] =
                m_dv + av[i] + eta_l * dv[i] - loads.forces[i] + ops.stiff.row_dot(i, &uth) - bt_p;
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
        let elastic_j = self.elastic_j(&next.ku, &level.u1, &level.p_level1)?;
        let mut flows = vec![
            EnergyFlow::dissipated("viscous_j", viscous_j),
            EnergyFlow::dissipated("damping_j", damping_j),
            EnergyFlow::supplied("body_work_j", body_work_j),
            EnergyFlow::supplied("wall_work_j", wall_work_j),
            EnergyFlow::dissipated("convection_j", convection_j),
        ];
        for (name, load) in &loads.term_loads {
            flows.push(EnergyFlow::supplied(name, dt * dot(vth, load)));
        }
        let rec = EnergyStep::close(t1, (kinetic_j, elastic_j), (kinetic0, elastic0), flows);
        Ok((rec, r))
    }

    /// `(v¹ − v)/Δt`.
    fn acceleration(&self, v1: &[f64], dt: f64) -> Vec<f64> {
        v1.iter()
            .zip(&self.state.v)
            .map(|(a, b)| (a - b) / dt)
            .collect()
    }

    /// Stage 9: the fluid force on each tagged boundary (reaction form).
    fn boundary_forces(
        &self,
        pred: &Prediction,
        loads: &StepLoads,
        level: &NewLevel,
        times: StepTimes,
    ) -> Result<Vec<ForceSample>, FsiError> {
        let n_v = self.ops.n_v;
        let dvel = if self.force_sets.is_empty() {
            Vec::new()
        } else {
            self.acceleration(&level.x[..2 * n_v], times.dt)
        };
        let p1 = &level.x[2 * n_v..];
        let convected = loads.convection.is_some().then_some(&pred.v_star[..]);
        let mut samples = Vec::new();
        for fs in &self.force_sets {
            let f = self.fluid_force(fs, &dvel, &level.v_theta, convected, p1)?;
            samples.push(ForceSample {
                t_s: times.t1,
                drag_n_per_m: f[0],
                lift_n_per_m: f[1],
            });
        }
        Ok(samples)
    }

    /// Stage 10: the new state, the divergence guard, the records.
    fn commit(
        &mut self,
        level: NewLevel,
        rec: EnergyStep,
        residual: Vec<f64>,
        samples: Vec<ForceSample>,
        clock: Instant,
        t1: f64,
    ) -> Result<EnergyStep, FsiError> {
        let n_v = self.ops.n_v;
        let NewLevel {
            mut x,
            u1,
            p_level1,
            next,
            ..
        } = level;
        let p1 = x.split_off(2 * n_v);
        let st = &self.state;
        let new_state = FsiState {
            t_s: t1,
            step: st.step + 1,
            v_prev: st.v.clone(),
            v: x,
            u: u1,
            p: p1,
            p_level: p_level1,
        };
        self.state = new_state;
        self.energy_cache = Some((self.state.step, rec.kinetic_j, rec.elastic_j));
        self.products = Some(next);
        self.last_r = residual;
        self.energy_in_j += rec
            .flows
            .iter()
            .filter(|f| f.kind == FlowKind::Supplied)
            .map(|f| f.work_j.abs())
            .sum::<f64>();
        let total = rec.kinetic_j + rec.elastic_j;
        let input = self.energy0_j + self.energy_in_j;
        if let Some(why) = energy_growth(total, input, self.params.energy_growth_limit) {
            return Err(self.diverged(t1, why));
        }
        self.output.energy.push(rec.clone());
        for (fh, s) in self.output.forces.iter_mut().zip(samples) {
            fh.samples.push(s);
        }
        self.output.stats.steps += 1;
        self.output.stats.refinement_steps = self.lu.refinements();
        self.output.stats.step_s += clock.elapsed().as_secs_f64();
        Ok(rec)
    }
}
