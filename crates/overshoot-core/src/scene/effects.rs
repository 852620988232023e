//! `[effects]`: physics and setup effects beyond the study's model, each
//! neutral by default (a scene without the section is the study's model).
//!
//! These are the effects that need values of their own; the effect terms
//! of the diagnosis that are existing scene values (zonular pretension,
//! IOP, the vitreous viscosity, the rotation centre, geometric
//! nonlinearity, the lens thickness) are named in `model::effects`, which
//! also documents every term's physics, neutral value and range.
//!
//! * **Stage overshoot** — the stage runs past its target by
//!   `stage_overshoot` and returns as a damped oscillation of
//!   `stage_overshoot_frequency` and `stage_overshoot_damping_ratio`
//!   (velocity continuous at the turn). 0° = the commanded trapezoid.
//! * **Globe compliance** — the globe is held by a torsional spring–damper:
//!   its angle follows the stage's through a second-order response of
//!   `globe_natural_frequency` and `globe_damping_ratio`. 0 Hz = rigidly
//!   held.
//!
//! * **In-plane gravity** — `gravity` (m/s², default 0) pointing along
//!   `gravity_direction` in the lab frame (default −90°: −y). The study's
//!   stage turns about a vertical axis, so gravity is normal to the
//!   model's plane and this is 0; a tilted stage or a vertical section
//!   puts a component in the plane. Solver term: `fsi::terms::gravity`.
//!
//! Stage overshoot and globe compliance change the rotation that drives the
//! FSI and the globe angle the optics sees, on the full and the fast model
//! alike (`model::effects::rotation`).

use super::quantity::{Acceleration, Angle, Frequency, Quantity};
use super::validate::Validator;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffectsParams {
    /// How far the stage runs past its target before it returns. Default
    /// 0 deg (none); 0…10 deg.
    #[serde(default = "zero_angle")]
    pub stage_overshoot: Quantity<Angle>,
    /// Frequency of the stage's return oscillation. Default 30 Hz; 1…1000 Hz.
    #[serde(default = "stage_frequency")]
    pub stage_overshoot_frequency: Quantity<Frequency>,
    /// Damping ratio of the stage's return. Default 0.3; 0.02…2.
    #[serde(default = "stage_damping")]
    pub stage_overshoot_damping_ratio: f64,
    /// Natural frequency of the globe on its holder. Default 0 Hz (rigidly
    /// held); else 2…2000 Hz.
    #[serde(default = "zero_frequency")]
    pub globe_natural_frequency: Quantity<Frequency>,
    /// Damping ratio of the globe on its holder. Default 0.3; 0.02…5.
    #[serde(default = "globe_damping")]
    pub globe_damping_ratio: f64,
    /// In-plane gravity (magnitude). Default 0 m/s² (normal to the plane);
    /// 0…100 m/s².
    #[serde(default = "zero_acceleration")]
    pub gravity: Quantity<Acceleration>,
    /// Direction of in-plane gravity in the lab frame, counter-clockwise
    /// from +x. Default −90 deg (−y); −180…180 deg.
    #[serde(default = "down")]
    pub gravity_direction: Quantity<Angle>,
}

fn zero_angle() -> Quantity<Angle> {
    Quantity::new(0.0, "deg").expect("deg is an angle unit")
}
fn stage_frequency() -> Quantity<Frequency> {
    Quantity::new(30.0, "Hz").expect("Hz is a frequency unit")
}
fn zero_frequency() -> Quantity<Frequency> {
    Quantity::new(0.0, "Hz").expect("Hz is a frequency unit")
}
fn zero_acceleration() -> Quantity<Acceleration> {
    Quantity::new(0.0, "m/s^2").expect("m/s^2 is an acceleration unit")
}
fn down() -> Quantity<Angle> {
    Quantity::new(-90.0, "deg").expect("deg is an angle unit")
}
fn stage_damping() -> f64 {
    0.3
}
fn globe_damping() -> f64 {
    0.3
}

impl Default for EffectsParams {
    /// Every effect neutral.
    fn default() -> Self {
        Self {
            stage_overshoot: zero_angle(),
            stage_overshoot_frequency: stage_frequency(),
            stage_overshoot_damping_ratio: stage_damping(),
            globe_natural_frequency: zero_frequency(),
            globe_damping_ratio: globe_damping(),
            gravity: zero_acceleration(),
            gravity_direction: down(),
        }
    }
}

impl EffectsParams {
    /// Whether every value is its default (the section is then not written).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Whether every effect is neutral (the study's model).
    pub fn is_neutral(&self) -> bool {
        self.stage_overshoot.si() == 0.0
            && self.globe_natural_frequency.si() == 0.0
            && self.gravity.si() == 0.0
    }

    /// In-plane gravity in the lab frame (m/s²), `None` when 0.
    pub fn gravity_m_s2(&self) -> Option<[f64; 2]> {
        let g = self.gravity.si();
        let (s, c) = self.gravity_direction.si().sin_cos();
        (g > 0.0).then_some([g * c, g * s])
    }

    pub(crate) fn validate(&self, v: &mut Validator) {
        let e = "effects";
        v.quantity(
            &format!("{e}.stage_overshoot"),
            &self.stage_overshoot,
            0.0,
            10.0,
            "deg",
        );
        v.quantity(
            &format!("{e}.stage_overshoot_frequency"),
            &self.stage_overshoot_frequency,
            1.0,
            1000.0,
            "Hz",
        );
        v.number(
            &format!("{e}.stage_overshoot_damping_ratio"),
            self.stage_overshoot_damping_ratio,
            0.02,
            2.0,
        );
        let f = self.globe_natural_frequency.si();
        v.require(
            &format!("{e}.globe_natural_frequency"),
            f == 0.0 || (2.0..=2000.0).contains(&f),
            format!("{f} Hz: must be 0 Hz (rigidly held) or within 2…2000 Hz"),
        );
        v.number(
            &format!("{e}.globe_damping_ratio"),
            self.globe_damping_ratio,
            0.02,
            5.0,
        );
        v.quantity(&format!("{e}.gravity"), &self.gravity, 0.0, 100.0, "m/s^2");
        v.quantity(
            &format!("{e}.gravity_direction"),
            &self.gravity_direction,
            -180.0,
            180.0,
            "deg",
        );
    }
}
