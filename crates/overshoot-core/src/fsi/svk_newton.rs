//! Modified Newton iterations for the St. Venant–Kirchhoff remainder in
//! the time step (`geometric_nonlinearity = true`).
//!
//! The step solves `S x = b + g(x)` for `x = (v¹, p)`: `S` the linear step
//! matrix, `b` its right-hand side, `g(x)` the SVK remainders at the θ-point
//! (`−∫ N : ∇w` on the momentum rows, `∫ ψ ½|∇u|² / (θ²Δt)` on the solid
//! pressure rows, see [`super::nonlinear`]). The factorised matrix is
//! `J = S + T`, `T` the consistent tangent of `−g` at some state
//! ([`SvkTangent`]; `T = 0` before the first tangent, which makes these
//! iterations the plain Picard corrections of the linear matrix). With the
//! predicted `x⁰` (the extrapolated θ-point) the first solve is
//! `J x¹ = b + g(x⁰) + T x⁰`, then
//!
//! ```text
//! R(xᵏ⁺¹) = b + g(xᵏ⁺¹) − S xᵏ⁺¹ = g(xᵏ⁺¹) − g(xᵏ) + T (xᵏ⁺¹ − xᵏ)
//! xᵏ⁺² = xᵏ⁺¹ + J⁻¹ R(xᵏ⁺¹)
//! ```
//!
//! (exact, because each solve is), until the velocity increment is below
//! [`NEWTON_TOLERANCE`] of the velocity. `T` is rebuilt — one numeric
//! refactorisation, same pattern — only when a step needed more than
//! [`REFRESH_AFTER_CORRECTIONS`] corrections (then at the next step's
//! predicted state), when the increments of a step shrink by less than
//! [`SLOW_CONTRACTION`] per correction or it does not converge in
//! [`MAX_CORRECTIONS`] (then at once, at the current iterate, up to
//! [`MAX_REBUILDS_PER_STEP`] times: full Newton for a hard step), or with
//! the damping level (the matrix is refactorised anyway). A step that
//! fails after that is reported as diverged.

use std::time::Instant;

use super::error::FsiError;
use super::nonlinear::{SvkRemainder, SvkTangent, svk_remainder_forces};
use super::operators::Operators;
use super::solver::FsiState;
use super::step_solver::StepSolver;

/// Converged when `max |Δv| ≤ NEWTON_TOLERANCE · (max |v| + max |u_θ|/(θΔt))`.
pub(super) const NEWTON_TOLERANCE: f64 = 1e-7;
/// Corrections per round before the tangent is rebuilt (or the step fails).
pub(super) const MAX_CORRECTIONS: usize = 10;
/// A round stops early (for a new tangent) once a correction shrinks the
/// velocity increment by less than this factor.
pub(super) const SLOW_CONTRACTION: f64 = 0.25;
/// Tangent rebuilds inside one step before it is reported as diverged.
pub(super) const MAX_REBUILDS_PER_STEP: usize = 4;
/// A step needing more corrections than this rebuilds the tangent for the
/// next step.
pub(super) const REFRESH_AFTER_CORRECTIONS: usize = 3;

/// The Newton state carried from step to step.
#[derive(Debug, Default)]
pub(super) struct SvkNewton {
    /// The tangent in the current factorisation (`None`: the linear matrix).
    pub tangent: Option<SvkTangent>,
    /// Rebuild the tangent before the next step.
    pub refresh_due: bool,
}

/// What one round of corrections did.
pub(super) struct Round {
    pub corrections: usize,
    pub converged: bool,
    /// `max |Δv| / max |v|` of the last correction.
    pub last_ratio: f64,
    pub solve_s: f64,
    /// Why a correction failed (the round stopped there): the linear
    /// solver's error, or a NaN/infinite increment.
    pub failure: Option<String>,
}

/// The θ-point displacement `u + θΔt (θ v¹ + (1 − θ) v)` of a new velocity.
pub(super) fn theta_point_displacement(st: &FsiState, v1: &[f64], dt: f64, th: f64) -> Vec<f64> {
    (0..st.u.len())
        .map(|i| st.u[i] + th * dt * (th * v1[i] + (1.0 - th) * st.v[i]))
        .collect()
}

/// `max |Δv| / (max |v| + max |u_θ| / (θΔt) + 1e-15 m/s)` over the
/// velocity unknowns: the increment against the velocity, or in a nearly
/// static step (v → 0) against the displacement per step.
fn increment_ratio(dx: &[f64], x: &[f64], u_th: &[f64], theta_dt_s: f64, n_v2: usize) -> f64 {
    let max_abs = |a: &[f64]| a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    max_abs(&dx[..n_v2]) / (max_abs(&x[..n_v2]) + max_abs(u_th) / theta_dt_s + 1e-15)
}

/// Everything one round of corrections reads and updates.
pub(super) struct Iterate<'a> {
    /// The current iterate `xᵏ⁺¹` (velocities, then pressures).
    pub x: &'a mut [f64],
    /// `g` at the previous iterate, as remainders.
    pub remainder: &'a mut SvkRemainder,
    /// `T (xᵏ⁺¹ − xᵏ)` of the last solve (with its factor's `T`).
    pub t_dx: &'a mut Vec<f64>,
    /// The momentum forces (`− N` inside), kept at the latest remainder.
    pub forces: &'a mut [f64],
}

/// Up to [`MAX_CORRECTIONS`] corrections `x += J⁻¹ R(x)` with the factor in
/// `lu` (whose tangent term is `tangent`); at least one, and it stops
/// early when the increments shrink by less than [`SLOW_CONTRACTION`] (the
/// tangent is too far from the iterate).
pub(super) fn correct(
    ops: &Operators,
    lu: &StepSolver,
    tangent: Option<&SvkTangent>,
    st: &FsiState,
    (dt, th): (f64, f64),
    it: Iterate<'_>,
) -> Result<Round, FsiError> {
    let (n_v2, n_p, n) = (2 * ops.n_v, ops.n_p, ops.n());
    let mut round = Round {
        corrections: 0,
        converged: false,
        last_ratio: f64::INFINITY,
        solve_s: 0.0,
        failure: None,
    };
    while round.corrections < MAX_CORRECTIONS {
        let u_th = theta_point_displacement(st, &it.x[..n_v2], dt, th);
        let nl = svk_remainder_forces(ops, &u_th, &it.x[n_v2..])?;
        let mut dx = vec![0.0; n];
        for i in 0..n_v2 {
            let d = nl.force[i] - it.remainder.force[i];
            it.forces[i] -= d;
            if !ops.dirichlet.is_fixed[i] {
                dx[i] = -d + it.t_dx[i];
            }
        }
        for k in 0..n_p {
            if ops.p_solid[k] && !ops.is_fixed_unknown(n_v2 + k) {
                dx[n_v2 + k] = (nl.constraint[k] - it.remainder.constraint[k]) / (th * th * dt)
                    + it.t_dx[n_v2 + k];
            }
        }
        *it.remainder = nl;
        let clock = Instant::now();
        let solved = lu.solve_in_place(&mut dx);
        round.solve_s += clock.elapsed().as_secs_f64();
        if let Err(e) = solved {
            round.failure = Some(format!("the linear solve failed: {e}"));
            return Ok(round);
        }
        if dx.iter().any(|v| !v.is_finite()) {
            round.failure = Some("NaN or infinity in the increment".into());
            return Ok(round);
        }
        for (xi, d) in it.x.iter_mut().zip(&dx) {
            *xi += d;
        }
        *it.t_dx = match tangent {
            Some(t) => t.apply(ops, &dx),
            None => vec![0.0; n],
        };
        round.corrections += 1;
        let ratio = increment_ratio(&dx, it.x, &u_th, th * dt, n_v2);
        let slow = round.corrections >= 2 && ratio > SLOW_CONTRACTION * round.last_ratio;
        round.last_ratio = ratio;
        if ratio <= NEWTON_TOLERANCE {
            round.converged = true;
            break;
        }
        if slow {
            break;
        }
    }
    Ok(round)
}
