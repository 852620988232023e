//! The motion of a synthetic experiment: lens pose and globe angle over time.
//!
//! [`solve_motion`] applies the model effects (zonular modulus scale,
//! stage overshoot) to the scene and runs the forward model
//! (`model::run_forward`, full FE solver); the lens pose and the globe
//! angle come from `model::Motion` (decentration along +x, globe angle
//! relative to the camera, `θ(t) − Θ`).
//!
//! Stage overshoot: the trapezoid is replaced by a sampled ω(t) profile (every
//! 0.1 ms) equal to the trapezoid's plus the derivative of
//! `Δθ(s) = A·sin(2π f s)·e^(−s/τ)/n`, s = t − t_stop ≥ 0 (see
//! [`super::effects`]), so the solver and the optics see the same ringing globe.

use super::SynthError;
use super::effects::{Effects, STAGE_RING_DECAY_S, STAGE_RING_HZ};
use crate::fsi::{RotationProfile, RunControl};
use crate::model::{ForwardOverrides, ForwardRequest, ModelKind, run_forward};
use crate::progress::Progress;
use crate::scene::{MeshPreset, RotationParams, Scene};
use serde::Serialize;
use std::path::Path;

pub use crate::model::Motion;

/// Settings of the FSI part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotionSettings {
    pub preset: MeshPreset,
    /// Replace the scene's end time (s); `None` = rotation + settling.
    pub end_s: Option<f64>,
    /// Replace the scene's time step (s).
    pub dt_s: Option<f64>,
}

impl Default for MotionSettings {
    fn default() -> Self {
        MotionSettings {
            preset: MeshPreset::Coarse,
            end_s: None,
            dt_s: None,
        }
    }
}

/// The stage-overshoot angle Δθ(t) (rad) and its rate (rad/s) after `t_stop_s`.
pub fn stage_overshoot(amplitude_deg: f64, t_stop_s: f64, t_s: f64) -> (f64, f64) {
    let s = t_s - t_stop_s;
    if s <= 0.0 || amplitude_deg == 0.0 {
        return (0.0, 0.0);
    }
    let (w, tau) = (std::f64::consts::TAU * STAGE_RING_HZ, STAGE_RING_DECAY_S);
    // Peak of sin(w s) e^(−s/τ): at w s* = atan(w τ).
    let s_peak = (w * tau).atan() / w;
    let norm = (w * s_peak).sin() * (-s_peak / tau).exp();
    let a = amplitude_deg.to_radians() / norm;
    let e = (-s / tau).exp();
    (
        a * (w * s).sin() * e,
        a * e * (w * (w * s).cos() - (w * s).sin() / tau),
    )
}

/// The trapezoid of the scene (the only profile a synthetic run accepts).
pub fn scene_trapezoid(scene: &Scene) -> Result<(RotationProfile, f64), SynthError> {
    match &scene.rotation {
        RotationParams::Trapezoidal { angle, .. } => Ok((
            crate::fsi::from_scene::trapezoid_profile(&scene.rotation)
                .ok_or(SynthError::MeasuredRotation)?,
            angle.si(),
        )),
        RotationParams::Measured { .. } => Err(SynthError::MeasuredRotation),
    }
}

/// The trapezoid plus the stage overshoot, sampled every 0.1 ms to `end_s`.
fn overshooting_profile(
    trapezoid: &RotationProfile,
    amplitude_deg: f64,
    end_s: f64,
) -> RotationProfile {
    let t_stop = trapezoid.end_s();
    let n = (end_s / 1e-4).ceil() as usize + 2;
    let t_s: Vec<f64> = (0..n).map(|k| k as f64 * 1e-4).collect();
    let omega_rad_s = t_s
        .iter()
        .map(|&t| trapezoid.omega_rad_s(t) + stage_overshoot(amplitude_deg, t_stop, t).1)
        .collect();
    RotationProfile::Sampled { t_s, omega_rad_s }
}

struct Forward<'a> {
    progress: &'a Progress<'a>,
}

impl RunControl for Forward<'_> {
    fn progress(&self, fraction: f64, _t_s: f64) {
        self.progress.report(fraction, "FSI solve");
    }
    fn cancelled(&self) -> bool {
        self.progress.check().is_err()
    }
}

/// Apply the scene-level effects (zonular modulus) to a copy of `scene`.
pub fn scene_with_effects(scene: &Scene, effects: &Effects) -> Scene {
    let mut s = scene.clone();
    let e = &mut s.zonules.youngs_modulus;
    *e = e.with_si(e.si() * effects.zonule_modulus_scale);
    s
}

/// Run the FSI solver on `scene` with the model effects and return the motion.
pub fn solve_motion(
    scene: &Scene,
    scene_dir: Option<&Path>,
    effects: &Effects,
    settings: &MotionSettings,
    progress: &Progress,
) -> Result<Motion, SynthError> {
    let (trapezoid, _) = scene_trapezoid(scene)?;
    let t_stop_s = trapezoid.end_s();
    let scene = scene_with_effects(scene, effects);
    let end_s = match settings.end_s {
        Some(e) => e,
        None => t_stop_s + scene.simulation.settle_duration.si(),
    };
    if end_s <= t_stop_s {
        return Err(SynthError::NothingToRecord { end_s, t_stop_s });
    }
    let rotation = (effects.stage_overshoot_deg != 0.0)
        .then(|| overshooting_profile(&trapezoid, effects.stage_overshoot_deg, end_s));
    let request = ForwardRequest {
        scene,
        scene_dir: scene_dir.map(Path::to_path_buf),
        mesh: None,
        overrides: ForwardOverrides {
            preset: Some(settings.preset),
            end_s: settings.end_s,
            dt_s: settings.dt_s,
            convection: None,
            rotation,
        },
        model: ModelKind::Full,
    };
    let run = run_forward(&request, &Forward { progress }, &mut |_| {})?;
    run.completed()?;
    let mut motion = run.motion()?;
    let preset = match settings.preset {
        MeshPreset::Coarse => "coarse",
        MeshPreset::Paper => "paper",
    };
    motion.source = format!(
        "fsi {preset} mesh, {} unknowns",
        run.output.stats.n_unknowns
    );
    Ok(motion)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_overshoot_peaks_at_its_amplitude_and_its_rate_is_the_derivative() {
        let t_stop = 0.08;
        let peak = (0..2000)
            .map(|k| stage_overshoot(1.5, t_stop, t_stop + k as f64 * 1e-5).0)
            .fold(f64::MIN, f64::max);
        assert!(
            (peak.to_degrees() - 1.5).abs() < 1e-4,
            "{}",
            peak.to_degrees()
        );
        for t in [0.081, 0.09, 0.11] {
            let h = 1e-7;
            let fd = (stage_overshoot(1.5, t_stop, t + h).0
                - stage_overshoot(1.5, t_stop, t - h).0)
                / (2.0 * h);
            let rate = stage_overshoot(1.5, t_stop, t).1;
            assert!(
                (fd - rate).abs() < 1e-6 * rate.abs().max(1.0),
                "{fd} vs {rate}"
            );
        }
        assert_eq!(stage_overshoot(1.5, t_stop, 0.05), (0.0, 0.0));
    }

    #[test]
    fn the_sampled_overshooting_profile_keeps_the_trapezoids_angle_before_the_stop() {
        let (trap, total) = scene_trapezoid(&Scene::porcine_default()).unwrap();
        let p = overshooting_profile(&trap, 2.0, 0.2);
        for t in [0.02, 0.05, 0.075] {
            assert!((p.angle_rad(t) - trap.angle_rad(t)).abs() < 1e-4, "t {t}");
        }
        // Final angle returns to the target; the peak overshoot is ≈ 2°.
        assert!((p.angle_rad(0.2) - total).abs().to_degrees() < 0.05);
        let over = (0..1000)
            .map(|k| (p.angle_rad(trap.end_s() + k as f64 * 1e-4) - total).to_degrees())
            .fold(f64::MIN, f64::max);
        assert!((over - 2.0).abs() < 0.05, "{over}");
    }

    #[test]
    fn the_zonule_effect_scales_only_the_zonular_modulus() {
        let s = Scene::porcine_default();
        let e = Effects {
            zonule_modulus_scale: 0.1,
            ..Effects::default()
        };
        let t = scene_with_effects(&s, &e);
        assert!((t.zonules.youngs_modulus.si() - 0.1 * s.zonules.youngs_modulus.si()).abs() < 1e-6);
        assert_eq!(t.materials, s.materials);
    }
}
