//! # Term: uniform gravity, fixed in the lab frame
//!
//! Body force `ρ g_frame(t) · ramp(t)` on every moving element, with
//! `g_frame = R(−θ(t)) g` the lab vector turned into the rotating frame
//! and `ramp` the solver's `(1 − cos(π t / ramp_s))/2` (1 after `ramp_s`,
//! and from the start for `ramp_s = 0`). Discretely the load on velocity
//! dof `i` is `g · ∫ ρ φ_i = g · Σ_j M_ij` (the P2 basis sums to one).
//!
//! * Parameters: [`FsiParams::gravity`] ([`Gravity`]); case files set it
//!   with `[physics] gravity`, scenes with `effects.gravity` and
//!   `effects.gravity_direction` (in-plane component; the study's stage
//!   turns about a vertical axis, so there it is 0).
//! * Energy: its work is the flow `gravity_work_j` (supplied).
//! * Reduced model: not projected (refused).
//! * Verified on Turek–Hron CSM1 (`verification::turek_hron_csm`) and
//!   the hydrostatic and free-fall tests of `fsi::gravity_tests`.

use serde::{Deserialize, Serialize};

use super::{FsiTerm, LoadContext, ReducedSupport, SceneKeyDoc, TermEnergy, TermEntry, TermInput};
use crate::fsi::operators::{Operators, ramp};
use crate::fsi::params::{FsiParams, ParamError, range};
use crate::mesh::TriMesh;
use crate::scene::Scene;

/// A uniform gravitational acceleration, fixed in the lab (inertial) frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gravity {
    /// The acceleration in the lab frame (m/s²), e.g. `[0, −9.81]`.
    pub accel_m_s2: [f64; 2],
    /// Time over which it is switched on (s), ≥ 0.
    pub ramp_s: f64,
}

impl Gravity {
    /// The ramped acceleration at `t_s` in a frame turned by `angle_rad`
    /// (counter-clockwise) against the lab: `ramp(t) R(−θ) g` (m/s²).
    pub fn in_frame(&self, angle_rad: f64, t_s: f64) -> [f64; 2] {
        let (s, c) = angle_rad.sin_cos();
        let r = ramp(t_s, self.ramp_s);
        let [gx, gy] = self.accel_m_s2;
        [r * (c * gx + s * gy), r * (-s * gx + c * gy)]
    }
}

pub const ENTRY: TermEntry = TermEntry {
    name: "gravity",
    summary: "uniform gravity fixed in the lab frame, turned into the rotating frame",
    scene_keys: &[
        SceneKeyDoc {
            key: "effects.gravity",
            unit: "m/s^2",
            help: "In-plane gravity, magnitude (0 = normal to the model plane, as on the study's stage)",
        },
        SceneKeyDoc {
            key: "effects.gravity_direction",
            unit: "rad",
            help: "Direction of in-plane gravity in the lab frame, counter-clockwise from +x (default −90°)",
        },
    ],
    reduced: ReducedSupport::Refused("gravity is not projected"),
    validate,
    from_scene,
    build,
};

fn validate(params: &FsiParams, _mesh: Option<&TriMesh>) -> Result<(), ParamError> {
    let Some(g) = &params.gravity else {
        return Ok(());
    };
    for (i, a) in g.accel_m_s2.iter().enumerate() {
        range(
            format!("gravity.accel_m_s2[{i}]"),
            *a,
            a.is_finite(),
            "finite m/s²",
        )?;
    }
    range("gravity.ramp_s", g.ramp_s, g.ramp_s >= 0.0, "[0, ∞) s")
}

/// A scene's in-plane gravity acts from the start (the eye sits in it
/// before the stage moves).
fn from_scene(scene: &Scene, _mesh: &TriMesh, params: &mut FsiParams) {
    params.gravity = scene.effects.gravity_m_s2().map(|accel_m_s2| Gravity {
        accel_m_s2,
        ramp_s: 0.0,
    });
}

fn build(input: &TermInput) -> Option<Box<dyn FsiTerm>> {
    let g = input.params.gravity.clone()?;
    Some(Box::new(GravityTerm {
        gravity: g,
        rho_phi: Vec::new(),
    }))
}

/// Gravity in a solver: the lab vector and `∫ ρ φ_i` per velocity dof.
struct GravityTerm {
    gravity: Gravity,
    /// `∫ ρ φ_i` (kg/m per dof), from the assembled mass.
    rho_phi: Vec<f64>,
}

impl FsiTerm for GravityTerm {
    fn name(&self) -> &'static str {
        ENTRY.name
    }

    fn attach(&mut self, ops: &Operators) {
        // ∫ ρ φ_i = Σ_j M_ij (the P2 basis sums to one)
        let m = &ops.mass;
        self.rho_phi = (0..ops.n_v)
            .map(|i| m.val[m.row_ptr[i]..m.row_ptr[i + 1]].iter().sum())
            .collect();
    }

    fn add_load(&self, ctx: &LoadContext, forces: &mut [f64]) -> bool {
        let n_v = ctx.ops.n_v;
        let [gx, gy] = self.gravity.in_frame(ctx.frame_angle_rad, ctx.t_theta_s);
        for (i, m) in self.rho_phi.iter().enumerate() {
            forces[i] += gx * m;
            forces[n_v + i] += gy * m;
        }
        true
    }

    fn energy(&self) -> TermEnergy {
        TermEnergy::Supplied("gravity_work_j")
    }
}
