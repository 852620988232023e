//! The fast parametric model at the scene level: build once for a set of
//! training scenes (the corners and a spread of a fit's box), then the
//! [`Motion`] of any scene that differs from the base only in the keys the
//! fast model represents ([`fast_supports`]) in milliseconds.
//!
//! The physics and its limits are in `fsi::reduced::parametric`; this
//! layer maps scenes onto its points: `zonules.youngs_modulus`,
//! `zonules.pretension`, the damping control points
//! (`damping.points[i].time|value`) and the trapezoidal rotation
//! (`rotation.angle|peak_velocity|acceleration|deceleration|start_time`)
//! and the rotation effects (`effects.stage_overshoot*`,
//! `effects.globe_*`: they change only the time coefficients of the
//! rotation's loads, `model::effects::rotation`).
//! The box is the range the training scenes span (so they must include
//! its corners); a scene outside it is refused with the key and range.

use crate::fsi::RunControl;
use crate::fsi::from_scene::trapezoid_profile;
use crate::fsi::reduced::parametric::{
    ParameterBox, ParametricModel, ParametricOptions, ParametricPoint,
};
use crate::mesh::TriMesh;
use crate::scene::{RotationParams, Scene};

use super::effects::effective_rotation;
use super::error::ModelError;
use super::motion::Motion;
use super::request::ForwardRequest;
use super::run::{mesh_for, params_for};

/// Whether the fast model represents changes of the scene value `key`.
pub fn fast_supports(key: &str) -> bool {
    let damping_point = key
        .strip_prefix("damping.points[")
        .and_then(|rest| rest.split_once("]."))
        .is_some_and(|(i, field)| i.parse::<usize>().is_ok() && matches!(field, "time" | "value"));
    matches!(
        key,
        "effects.stage_overshoot"
            | "effects.stage_overshoot_frequency"
            | "effects.stage_overshoot_damping_ratio"
            | "effects.globe_natural_frequency"
            | "effects.globe_damping_ratio"
            | "zonules.youngs_modulus"
            | "zonules.pretension"
            | "rotation.angle"
            | "rotation.peak_velocity"
            | "rotation.acceleration"
            | "rotation.deceleration"
            | "rotation.start_time"
    ) || damping_point
}

/// The fast model of one base scene.
pub struct FastModel {
    model: ParametricModel,
    base: Scene,
    mesh: std::sync::Arc<TriMesh>,
    /// The last effective rotation: a fit's Jacobian columns of the
    /// zonules and the damping share their point's rotation, and sampling
    /// a stage overshoot or a compliant globe costs as much as a tenth of
    /// an evaluation.
    last_rotation: std::sync::Mutex<Option<RotationKey>>,
}

/// What an effective rotation depends on, and the rotation.
struct RotationKey {
    rotation: RotationParams,
    effects: crate::scene::EffectsParams,
    until_s: f64,
    profile: crate::fsi::rotation::RotationProfile,
}

/// The point of `scene` (its rotation with the scene's effects, sampled
/// to `until_s`) and the nominal stop (the commanded profile's end).
fn point_of(scene: &Scene, until_s: f64) -> Result<(ParametricPoint, f64), ModelError> {
    point_with(scene, until_s, None)
}

/// As [`point_of`], reusing the rotation of `cache` when the scene's
/// rotation and effects are the ones it holds (and keeping the new one).
fn point_with(
    scene: &Scene,
    until_s: f64,
    cache: Option<&std::sync::Mutex<Option<RotationKey>>>,
) -> Result<(ParametricPoint, f64), ModelError> {
    let commanded = match &scene.rotation {
        RotationParams::Trapezoidal { .. } => {
            trapezoid_profile(&scene.rotation).expect("a trapezoid")
        }
        RotationParams::Measured { .. } => {
            return Err(ModelError::BadOverride {
                name: "rotation",
                value: f64::NAN,
                reason: "the fast model takes the trapezoidal profile; a measured CSV runs on the full model".into(),
            });
        }
    };
    let t_stop_s = commanded.end_s();
    let cached = cache.and_then(|c| {
        let guard = c.lock().ok()?;
        let k = guard.as_ref()?;
        (k.rotation == scene.rotation && k.effects == scene.effects && k.until_s == until_s)
            .then(|| k.profile.clone())
    });
    let rotation = match cached {
        Some(profile) => profile,
        None => {
            let profile = effective_rotation(&commanded, &scene.effects, until_s)?;
            if let Some(mut guard) = cache.and_then(|c| c.lock().ok()) {
                *guard = Some(RotationKey {
                    rotation: scene.rotation.clone(),
                    effects: scene.effects.clone(),
                    until_s,
                    profile: profile.clone(),
                });
            }
            profile
        }
    };
    let point = ParametricPoint {
        zonule_modulus_pa: scene.zonules.youngs_modulus.si(),
        zonule_pretension_pa: scene.zonules.pretension.si(),
        damping_points: scene
            .damping
            .points
            .iter()
            .map(|p| (p.time.si(), p.value.si()))
            .collect(),
        rotation,
    };
    Ok((point, t_stop_s))
}

/// The box the points span.
fn span(points: &[ParametricPoint]) -> ParameterBox {
    let range = |f: &dyn Fn(&ParametricPoint) -> Vec<f64>| {
        points
            .iter()
            .flat_map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    ParameterBox {
        zonule_modulus_pa: range(&|p| vec![p.zonule_modulus_pa]),
        zonule_pretension_pa: range(&|p| vec![p.zonule_pretension_pa]),
        damping_pa_s: range(&|p| p.damping_points.iter().map(|d| d.1).collect()),
    }
}

impl FastModel {
    /// Builds the fast model of `request`'s scene (its mesh preset,
    /// overrides of Δt and end time) for the box `training` spans; every
    /// training scene must differ from the base only in supported keys.
    pub fn build(
        request: &ForwardRequest,
        training: &[Scene],
        opts: &ParametricOptions,
        control: &dyn RunControl,
    ) -> Result<Self, ModelError> {
        let mesh = mesh_for(request, &crate::progress::Progress::none())?;
        let (params, _, _) = params_for(request, &mesh)?;
        let zonules: Vec<String> = mesh
            .regions
            .iter()
            .filter(|r| r.name.to_lowercase().contains("zonule"))
            .map(|r| r.name.clone())
            .collect();
        let until_s = params.time.end_s;
        let mut points = vec![point_of(&request.scene, until_s)?.0];
        for s in training {
            points.push(point_of(s, until_s)?.0);
        }
        let bounds = span(&points);
        // the output-verified truncation checks the camera's Δx plane too
        let mut opts = opts.clone();
        if opts.output_channels.combination.is_none() {
            opts.output_channels.combination = Some((
                crate::study::porcine::EQ4_DX_PER_DEC_MM_MM,
                crate::study::porcine::EQ4_DX_PER_TILT_DEG_MM,
            ));
        }
        let model =
            ParametricModel::build(&mesh, &params, &zonules, &bounds, &points, &opts, control)?;
        Ok(Self {
            model,
            base: request.scene.clone(),
            mesh,
            last_rotation: std::sync::Mutex::new(None),
        })
    }

    /// The parametric model underneath (box, dimension, build figures).
    pub fn parametric(&self) -> &ParametricModel {
        &self.model
    }

    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The base scene of the build.
    pub fn base_scene(&self) -> &Scene {
        &self.base
    }

    /// The parametric point of `scene` (its rotation with the effects).
    pub fn point(&self, scene: &Scene) -> Result<ParametricPoint, ModelError> {
        let until_s = self.model.reference_params().time.end_s;
        Ok(point_with(scene, until_s, Some(&self.last_rotation))?.0)
    }

    /// The motion of `scene` (the base with supported keys changed).
    pub fn motion(&self, scene: &Scene) -> Result<Motion, ModelError> {
        let until_s = self.model.reference_params().time.end_s;
        let (point, t_stop_s) = point_with(scene, until_s, Some(&self.last_rotation))?;
        let output = self.model.evaluate_quiet(&point)?;
        let target_rad = match &scene.rotation {
            RotationParams::Trapezoidal { angle, .. } => angle.si(),
            RotationParams::Measured { .. } => unreachable!("refused by point_of"),
        };
        Motion::from_output(
            &output,
            &point.rotation,
            target_rad,
            t_stop_s,
            format!(
                "fast parametric model, dimension {}",
                self.model.dimension()
            ),
        )
    }
}

/// One varied scene value of a box: its key and SI bounds; `log` spaces
/// its training values logarithmically (positive bounds only).
#[derive(Clone, Debug, PartialEq)]
pub struct KeyRange {
    pub key: String,
    pub lo_si: f64,
    pub hi_si: f64,
    pub log: bool,
}

/// A deterministic spread of points in [0, 1)^d (Halton sequence).
pub fn halton(index: usize, dims: usize) -> Vec<f64> {
    const PRIMES: [usize; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    (0..dims)
        .map(|d| {
            let b = PRIMES[d % PRIMES.len()];
            let (mut f, mut r, mut i) = (1.0, 0.0, index + 1);
            while i > 0 {
                f /= b as f64;
                r += f * (i % b) as f64;
                i /= b;
            }
            r
        })
        .collect()
}

/// The training scenes of a box: all keys at their lower bounds, all at
/// their upper bounds (so the box is spanned), and `interior` Halton points.
pub fn training_scenes(
    base: &Scene,
    ranges: &[KeyRange],
    interior: usize,
) -> Result<Vec<Scene>, crate::scene::keys::KeyError> {
    let at = |u: &[f64]| -> Result<Scene, crate::scene::keys::KeyError> {
        let mut s = base.clone();
        for (r, &x) in ranges.iter().zip(u) {
            let v = if r.log && r.lo_si > 0.0 {
                r.lo_si * (r.hi_si / r.lo_si).powf(x)
            } else {
                r.lo_si + (r.hi_si - r.lo_si) * x
            };
            s = crate::scene::keys::set_si(&s, &r.key, v)?;
        }
        Ok(s)
    };
    let d = ranges.len();
    let mut out = vec![at(&vec![0.0; d])?, at(&vec![1.0; d])?];
    for k in 0..interior {
        out.push(at(&halton(k, d))?);
    }
    Ok(out)
}
