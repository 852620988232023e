//! Matrix–vector products of the current state, carried from one step to
//! the next so that a step multiplies each operator with the new velocity
//! only.
//!
//! A step needs `M v`, `A v`, `D v`, `K u`, `K v`, `B u`, `B v` of the old
//! level (right-hand side) and of the new one (energy budget). Products
//! with the new velocity are computed once and kept for the next step;
//! the displacement products follow from `u^{n+1} = u^n + Δt v^θ` by
//! linearity, `K u^{n+1} = K u^n + Δt (θ K v^{n+1} + (1−θ) K v^n)`, and are
//! recomputed exactly every [`EXACT_EVERY_STEPS`] steps so that round-off
//! cannot drift.

use super::operators::Operators;
use super::solver::FsiState;

/// Steps between exact recomputations of the displacement products.
pub const EXACT_EVERY_STEPS: usize = 64;

/// Products of one time level (all in the `[x (n_v), y (n_v)]` layout,
/// pressures `n_p`).
#[derive(Clone, Debug)]
pub(crate) struct StateProducts {
    /// Step index of the state these belong to.
    pub step: usize,
    /// `M v`, `M v_prev` (ρ-mass, per component).
    pub mv: Vec<f64>,
    pub mv_prev: Vec<f64>,
    /// `A v` (fluid viscosity), `D v` (unit Kelvin–Voigt), `K v`, `K u`.
    pub av: Vec<f64>,
    pub dv: Vec<f64>,
    pub kv: Vec<f64>,
    pub ku: Vec<f64>,
    /// `B v`, `B u` (divergence).
    pub bv: Vec<f64>,
    pub bu: Vec<f64>,
}

/// `M v` for both velocity components.
pub(crate) fn mass_both(ops: &Operators, v: &[f64]) -> Vec<f64> {
    let n_v = ops.n_v;
    let mut out = vec![0.0; 2 * n_v];
    for c in 0..2 {
        let r = c * n_v..(c + 1) * n_v;
        ops.mass.mul_vec(&v[r.clone()], &mut out[r]);
    }
    out
}

struct VelocityProducts {
    mv: Vec<f64>,
    av: Vec<f64>,
    dv: Vec<f64>,
    kv: Vec<f64>,
    bv: Vec<f64>,
}

fn velocity_products(ops: &Operators, v: &[f64]) -> VelocityProducts {
    let n = 2 * ops.n_v;
    let mul = |m: &crate::fem::CsrMatrix, len: usize| {
        let mut y = vec![0.0; len];
        m.mul_vec(v, &mut y);
        y
    };
    VelocityProducts {
        mv: mass_both(ops, v),
        av: mul(&ops.visc, n),
        dv: mul(&ops.damp, n),
        kv: mul(&ops.stiff, n),
        bv: mul(&ops.div, ops.n_p),
    }
}

/// `(K u, B u)` of a displacement, computed exactly.
fn displacement_products(ops: &Operators, u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut ku = vec![0.0; 2 * ops.n_v];
    ops.stiff.mul_vec(u, &mut ku);
    let mut bu = vec![0.0; ops.n_p];
    ops.div.mul_vec(u, &mut bu);
    (ku, bu)
}

impl StateProducts {
    /// All products of `st`, computed from scratch.
    pub(crate) fn of_state(ops: &Operators, st: &FsiState) -> Self {
        let (ku, bu) = displacement_products(ops, &st.u);
        let mv_prev = mass_both(ops, &st.v_prev);
        Self::from_parts(st.step, velocity_products(ops, &st.v), mv_prev, ku, bu)
    }

    fn from_parts(
        step: usize,
        vp: VelocityProducts,
        mv_prev: Vec<f64>,
        ku: Vec<f64>,
        bu: Vec<f64>,
    ) -> Self {
        Self {
            step,
            mv: vp.mv,
            mv_prev,
            av: vp.av,
            dv: vp.dv,
            kv: vp.kv,
            ku,
            bv: vp.bv,
            bu,
        }
    }

    /// The products of the next level: velocity `v1`, displacement
    /// `u1 = u + Δt (θ v1 + (1−θ) v)`.
    pub(crate) fn advance(
        &self,
        ops: &Operators,
        v1: &[f64],
        u1: &[f64],
        dt_s: f64,
        theta: f64,
    ) -> Self {
        let vp = velocity_products(ops, v1);
        let step = self.step + 1;
        let (ku, bu) = if step.is_multiple_of(EXACT_EVERY_STEPS) {
            displacement_products(ops, u1)
        } else {
            let lin = |old: &[f64], new: &[f64], prev: &[f64]| -> Vec<f64> {
                old.iter()
                    .zip(new.iter().zip(prev))
                    .map(|(o, (n, p))| o + dt_s * (theta * n + (1.0 - theta) * p))
                    .collect()
            };
            (
                lin(&self.ku, &vp.kv, &self.kv),
                lin(&self.bu, &vp.bv, &self.bv),
            )
        };
        Self::from_parts(step, vp, self.mv.clone(), ku, bu)
    }

    /// `θ a_new + (1−θ) a_old` elementwise.
    pub(crate) fn blend(new: &[f64], old: &[f64], theta: f64) -> Vec<f64> {
        new.iter()
            .zip(old)
            .map(|(n, o)| theta * n + (1.0 - theta) * o)
            .collect()
    }
}
