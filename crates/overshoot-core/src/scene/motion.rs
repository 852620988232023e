//! `[rotation]`, `[simulation]` and `[damping]`: what drives the eye, how long
//! it is simulated, and the time-varying damping function C(t).

use super::quantity::{Angle, AngularAcceleration, AngularVelocity, Quantity, Time, Viscosity};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

/// How the rigid sclera rotates about the rotation centre (about +z).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum RotationParams {
    /// Trapezoidal velocity: accelerate, cruise at peak velocity, decelerate to rest.
    Trapezoidal {
        angle: Quantity<Angle>,
        peak_velocity: Quantity<AngularVelocity>,
        acceleration: Quantity<AngularAcceleration>,
        deceleration: Quantity<AngularAcceleration>,
        /// When the stage starts moving (simulation time 0 is at rest).
        start_time: Quantity<Time>,
    },
    /// A measured stage log: CSV with a header `t_s` and either `omega_deg_s` or
    /// `theta_deg` (path relative to the scene file).
    Measured { csv: String },
}

impl RotationParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        match self {
            RotationParams::Trapezoidal {
                angle,
                peak_velocity,
                acceleration,
                deceleration,
                start_time,
            } => {
                // the stage turns about +z (the solver and the optics assume it):
                // a negative angle is refused here rather than by the solver
                v.quantity("rotation.angle", angle, 0.0, 360.0, "deg");
                v.quantity(
                    "rotation.peak_velocity",
                    peak_velocity,
                    1.0,
                    20000.0,
                    "deg/s",
                );
                v.quantity("rotation.acceleration", acceleration, 10.0, 1e7, "deg/s^2");
                v.quantity("rotation.deceleration", deceleration, 10.0, 1e7, "deg/s^2");
                v.quantity("rotation.start_time", start_time, 0.0, 10.0, "s");
            }
            RotationParams::Measured { csv } => {
                v.require(
                    "rotation.csv",
                    !csv.trim().is_empty(),
                    "a measured profile needs a CSV path",
                );
            }
        }
    }
}

/// `[simulation]`: time span, step, output and the model switches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationParams {
    /// Simulated time after the rotation stops.
    pub settle_duration: Quantity<Time>,
    pub time_step: Quantity<Time>,
    /// Interval between stored frames (the study: 0.4 ms).
    pub output_interval: Quantity<Time>,
    /// St. Venant–Kirchhoff (F = I + ∇u) instead of small-strain elasticity.
    pub geometric_nonlinearity: bool,
    /// Convective term of Navier–Stokes (off: unsteady Stokes).
    pub convection: bool,
    /// Sparse factorisation of the step matrix: "ldlt" (default, symmetric,
    /// half the memory) or "lu" (the reference).
    #[serde(default)]
    pub linear_solver: LinearSolverKind,
}

impl SimulationParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.quantity(
            "simulation.settle_duration",
            &self.settle_duration,
            0.0,
            10.0,
            "s",
        );
        v.quantity("simulation.time_step", &self.time_step, 1e-7, 0.01, "s");
        v.quantity(
            "simulation.output_interval",
            &self.output_interval,
            1e-6,
            1.0,
            "s",
        );
        v.require(
            "simulation.output_interval",
            self.output_interval.si() >= self.time_step.si() * (1.0 - 1e-9),
            "the output interval must not be shorter than the time step",
        );
    }
}

/// Constitutive law through which C(t) acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingLaw {
    /// Kelvin–Voigt: extra viscous stress 2·C(t)·sym(∇v) in the listed solid regions.
    KelvinVoigt,
}

/// One control point of C(t).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingPoint {
    pub time: Quantity<Time>,
    pub value: Quantity<Viscosity>,
}

/// `[damping]`: the time-varying damping function C(t) of the study (Table 3),
/// as control points joined by a monotone cubic (no overshoot between points)
/// and held constant outside them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingParams {
    pub law: DampingLaw,
    /// Mesh regions the damping acts in, e.g. `["zonule_anterior", ...]`.
    pub regions: Vec<String>,
    pub points: Vec<DampingPoint>,
    /// Refactorise the solver matrix when C(t) leaves the band
    /// `[C_k/(1 + tol), C_k]` (see `fsi::DampingParams`). Default 0.5.
    #[serde(default = "default_level_tolerance")]
    pub level_tolerance: f64,
    /// Factorise once at C_max and keep the remainder explicit (faster, but
    /// its splitting error puts the history ≈ 30 % off at Δt 0.4 ms: BENCHMARKS.md,
    /// "Time-step convergence of the whole history"). Default false.
    #[serde(default)]
    pub single_factorisation: bool,
}

fn default_level_tolerance() -> f64 {
    0.5
}

impl DampingParams {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.require(
            "damping.points",
            !self.points.is_empty(),
            "C(t) needs at least one control point",
        );
        v.require(
            "damping.level_tolerance",
            self.level_tolerance > 0.0 && self.level_tolerance <= 1.0,
            "the refactorisation tolerance must be in (0, 1]",
        );
        for (i, p) in self.points.iter().enumerate() {
            v.quantity(
                &format!("damping.points[{i}].time"),
                &p.time,
                0.0,
                100.0,
                "s",
            );
            v.quantity(
                &format!("damping.points[{i}].value"),
                &p.value,
                0.0,
                1e6,
                "Pa*s",
            );
            if i > 0 {
                v.require(
                    &format!("damping.points[{i}].time"),
                    p.time.si() > self.points[i - 1].time.si(),
                    "control point times must increase strictly",
                );
            }
        }
    }

    /// C(t) in Pa·s: monotone piecewise-cubic (PCHIP, [`crate::interp::Pchip`])
    /// through the points, held constant outside them.
    pub fn value_pa_s(&self, t_s: f64) -> f64 {
        let ts: Vec<f64> = self.points.iter().map(|p| p.time.si()).collect();
        let cs: Vec<f64> = self.points.iter().map(|p| p.value.si()).collect();
        crate::interp::Pchip::new(&ts, &cs).value(t_s)
    }
}

/// Which sparse direct factorisation a solver uses for its step matrix.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearSolverKind {
    /// Symmetric-indefinite LDLᵀ on the row- and column-constrained matrix
    /// (`fem::ldlt`): half the factor storage of LU.
    #[default]
    Ldlt,
    /// LU with partial pivoting on the row-constrained matrix (reference).
    Lu,
}
