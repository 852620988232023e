//! The rotation the eye really makes: the commanded profile with the
//! scene's stage overshoot and globe compliance (`[effects]`), one
//! implementation for the full model, the fast model and `synth`.
//!
//! **Stage overshoot** (amplitude `A`, frequency `f_s`, damping ratio
//! `ζ_s < 1`): the stage runs the commanded trapezoid to `Θ + A` (same
//! peak velocity, acceleration and deceleration), arrives there at rest at
//! `t_p`, and returns to `Θ` as the free response of a damped oscillator
//! started at rest:
//!
//! ```text
//! θ_s(t) = Θ + A e^{−ζ_s ω_s τ} (cos ω_d τ + ζ_s ω_s/ω_d sin ω_d τ),   τ = t − t_p
//! ω_s(t) = −A (ω_s²/ω_d) e^{−ζ_s ω_s τ} sin ω_d τ,   ω_s = 2π f_s,  ω_d = ω_s √(1 − ζ_s²)
//! ```
//!
//! so the velocity is continuous at the turn and the return overshoots by
//! `A e^{−ζπ/√(1−ζ²)}` per half cycle.
//!
//! **Globe compliance** (natural frequency `f_g`, damping ratio `ζ_g`):
//! the globe is held by a torsional spring–damper on the stage,
//!
//! ```text
//! φ̈ = −2 ζ_g ω_g (φ̇ − θ̇_s) − ω_g² (φ − θ_s),   φ(0) = φ̇(0) = 0,
//! ```
//!
//! integrated by classical RK4 on a grid fine against the period
//! (`≤ 1/(64 f_g)` and ≤ 20 µs); the globe's angle `φ` then drives the FSI
//! (the rotating frame is the globe's) and the optics' globe angle.
//!
//! With both effects neutral the commanded profile is returned unchanged
//! (bit-identical runs). Otherwise the result is a sampled profile
//! ([`RotationProfile::Sampled`], ω at knots ≤ 20 µs apart, the
//! trapezoid's kinks among them) reaching `until_s`; the nominal stop of
//! the run stays the commanded profile's end (the stop axis of `model`).

use crate::fsi::rotation::RotationProfile;
use crate::scene::EffectsParams;

use super::super::error::ModelError;

/// Largest knot spacing of the sampled profile (s).
const MAX_KNOT_S: f64 = 20e-6;

/// The stage's motion: the commanded profile, or the overshooting one.
struct Stage<'a> {
    commanded: &'a RotationProfile,
    /// `(trapezoid to Θ + A, t_p, A rad, ω_s, ζ_s)` when the stage overshoots.
    overshoot: Option<(RotationProfile, f64, f64, f64, f64)>,
}

impl Stage<'_> {
    fn omega_rad_s(&self, t: f64) -> f64 {
        match &self.overshoot {
            None => self.commanded.omega_rad_s(t),
            Some((run, t_p, a, w, z)) => {
                if t <= *t_p {
                    run.omega_rad_s(t)
                } else {
                    let tau = t - t_p;
                    let wd = w * (1.0 - z * z).sqrt();
                    -a * (w * w / wd) * (-z * w * tau).exp() * (wd * tau).sin()
                }
            }
        }
    }

    /// Angle of the stage (rad), closed form.
    fn angle_rad(&self, t: f64) -> f64 {
        match &self.overshoot {
            None => self.commanded.angle_rad(t),
            Some((run, t_p, a, w, z)) => {
                if t <= *t_p {
                    run.angle_rad(t)
                } else {
                    let tau = t - t_p;
                    let wd = w * (1.0 - z * z).sqrt();
                    let target = run.angle_rad(*t_p) - a;
                    target
                        + a * (-z * w * tau).exp()
                            * ((wd * tau).cos() + z * w / wd * (wd * tau).sin())
                }
            }
        }
    }

    /// Knots the sampled profile must hold (kinks of the trapezoid, the turn).
    fn kinks(&self) -> Vec<f64> {
        let p = match &self.overshoot {
            None => self.commanded,
            Some((run, ..)) => run,
        };
        match p {
            RotationProfile::Trapezoidal { .. } => p.kink_times(),
            _ => Vec::new(),
        }
    }
}

/// The rotation of the eye for `commanded` with `effects`, sampled to
/// `until_s` (see the module doc). Errors name the effect and the reason.
pub fn effective_rotation(
    commanded: &RotationProfile,
    effects: &EffectsParams,
    until_s: f64,
) -> Result<RotationProfile, ModelError> {
    if effects.is_neutral() {
        return Ok(commanded.clone());
    }
    let bad = |reason: String| ModelError::BadOverride {
        name: "effects",
        value: f64::NAN,
        reason,
    };
    if !(until_s.is_finite() && until_s > 0.0) {
        return Err(bad(format!(
            "the run's end {until_s} s must be finite and > 0"
        )));
    }
    let a = effects.stage_overshoot.si();
    let overshoot = if a > 0.0 {
        let RotationProfile::Trapezoidal {
            angle_deg,
            peak_deg_s,
            accel_deg_s2,
            decel_deg_s2,
            start_s,
        } = commanded
        else {
            return Err(bad(
                "effects.stage_overshoot applies to the trapezoidal profile; a measured profile already holds the stage's own motion".into(),
            ));
        };
        let z = effects.stage_overshoot_damping_ratio;
        if z >= 1.0 {
            return Err(bad(format!(
                "effects.stage_overshoot_damping_ratio = {z}: an overshooting stage rings, so the ratio must be < 1"
            )));
        }
        let run = RotationProfile::Trapezoidal {
            angle_deg: angle_deg + a.to_degrees(),
            peak_deg_s: *peak_deg_s,
            accel_deg_s2: *accel_deg_s2,
            decel_deg_s2: *decel_deg_s2,
            start_s: *start_s,
        };
        let t_p = run.end_s();
        let w = 2.0 * std::f64::consts::PI * effects.stage_overshoot_frequency.si();
        Some((run, t_p, a, w, z))
    } else {
        None
    };
    let stage = Stage {
        commanded,
        overshoot,
    };
    let f_g = effects.globe_natural_frequency.si();
    let mut h = MAX_KNOT_S;
    if f_g > 0.0 {
        h = h.min(1.0 / (64.0 * f_g));
    }
    if let Some((_, _, _, w, _)) = &stage.overshoot {
        h = h.min(2.0 * std::f64::consts::PI / (64.0 * w));
    }
    // the knots: a uniform grid with the stage's kinks added
    let n = (until_s / h).ceil() as usize;
    let h = until_s / n as f64;
    let mut knots: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
    knots.extend(
        stage
            .kinks()
            .into_iter()
            .filter(|&t| t > 0.0 && t < until_s),
    );
    knots.sort_by(f64::total_cmp);
    knots.dedup_by(|a, b| (*a - *b).abs() < 1e-3 * h);
    let omega: Vec<f64> = if f_g > 0.0 {
        globe_response(
            &stage,
            &knots,
            2.0 * std::f64::consts::PI * f_g,
            effects.globe_damping_ratio,
        )
    } else {
        knots.iter().map(|&t| stage.omega_rad_s(t)).collect()
    };
    if omega.iter().any(|w| !w.is_finite()) {
        return Err(bad("the effective rotation is not finite".into()));
    }
    Ok(RotationProfile::Sampled {
        t_s: knots,
        omega_rad_s: omega,
    })
}

/// ω of the compliantly held globe at `knots` (RK4 between knots, the
/// stage's angle and velocity in closed form at the stages).
fn globe_response(stage: &Stage, knots: &[f64], w: f64, z: f64) -> Vec<f64> {
    let rhs = |t: f64, phi: f64, dphi: f64| -> (f64, f64) {
        let acc = -2.0 * z * w * (dphi - stage.omega_rad_s(t)) - w * w * (phi - stage.angle_rad(t));
        (dphi, acc)
    };
    let (mut phi, mut dphi) = (0.0, 0.0);
    let mut out = Vec::with_capacity(knots.len());
    out.push(dphi);
    for pair in knots.windows(2) {
        let (t, h) = (pair[0], pair[1] - pair[0]);
        let k1 = rhs(t, phi, dphi);
        let k2 = rhs(t + 0.5 * h, phi + 0.5 * h * k1.0, dphi + 0.5 * h * k1.1);
        let k3 = rhs(t + 0.5 * h, phi + 0.5 * h * k2.0, dphi + 0.5 * h * k2.1);
        let k4 = rhs(t + h, phi + h * k3.0, dphi + h * k3.1);
        phi += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        dphi += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        out.push(dphi);
    }
    out
}
