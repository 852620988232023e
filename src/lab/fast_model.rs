//! The lab's one fast parametric model (`model::fast`): its box, its
//! one-time build, and whether it can run a given scene.
//!
//! One model serves the live preview, the fits and the diagnosis, so its
//! box is the diagnosis's (`diagnosis::diagnosis_fast_model` spans the
//! same): the baseline fit's zonular modulus and damping minimum plus every
//! registry term the fast model carries (stage overshoot, globe
//! compliance, pretension), each over its registry range. The build is
//! cancellable (its `RunControl` is the job's) and shows progress.
//!
//! The fast model represents only some scene values ([`strip_fast`]): a
//! scene that differs from the build's base in anything else (a lens
//! thickness, the rotation, the mesh) needs a rebuild, and the lab says so
//! instead of showing a preview of the wrong scene.

use crate::worker::JobContext;
use overshoot_core::fit::{ParamSpec, Scale};
use overshoot_core::fsi::reduced::parametric::ParametricOptions;
use overshoot_core::model::effects::REGISTRY;
use overshoot_core::model::fast::{KeyRange, training_scenes};
use overshoot_core::model::{FastModel, ForwardOverrides, ForwardRequest, ModelKind};
use overshoot_core::scene::quantity::Quantity;
use overshoot_core::scene::{MeshPreset, Scene};
use std::sync::Arc;
use std::time::Instant;

/// How the lab builds its fast model.
#[derive(Clone, Debug)]
pub struct FastModelSettings {
    /// Preset, Δt and end time of the model runs (default: the coarse
    /// preset, the scene's Δt and span).
    pub overrides: ForwardOverrides,
    /// The parametric model's options (default: `ParametricOptions::default()`,
    /// the accuracy the fits verified).
    pub options: ParametricOptions,
    /// The varied scene values and their boxes (default: [`default_ranges`]).
    /// Empty = the default.
    pub ranges: Vec<KeyRange>,
    /// Halton training points inside the box, beyond its two corners
    /// (default 8, the diagnosis's).
    pub training_interior: usize,
}

impl Default for FastModelSettings {
    fn default() -> Self {
        Self {
            overrides: ForwardOverrides {
                preset: Some(MeshPreset::Coarse),
                ..Default::default()
            },
            options: ParametricOptions::default(),
            ranges: Vec::new(),
            training_interior: 8,
        }
    }
}

/// The default box: the diagnosis baseline's free values and every fast
/// registry term's parameters over their search ranges for `base`.
pub fn default_ranges(base: &Scene) -> Vec<KeyRange> {
    let mut ranges: Vec<KeyRange> = [
        "zonules.youngs_modulus=10kPa..2MPa",
        "damping.points[1].value=0.5..50 Pa*s",
    ]
    .iter()
    .filter_map(|t| ParamSpec::parse(t).ok())
    .map(|p| KeyRange {
        key: p.key.clone(),
        lo_si: p.lo_si,
        hi_si: p.hi_si,
        log: p.scale == Scale::Log,
    })
    .collect();
    for term in REGISTRY.iter().filter(|t| t.fast) {
        for p in term.params {
            if ranges.iter().any(|r| r.key == p.key) {
                continue;
            }
            if let Ok((lo_si, hi_si)) = p.bounds_si(base) {
                ranges.push(KeyRange {
                    key: p.key.to_string(),
                    lo_si,
                    hi_si,
                    log: p.log && lo_si > 0.0,
                });
            }
        }
    }
    ranges
}

/// The ranges `settings` builds over for `base`.
pub fn ranges_for(settings: &FastModelSettings, base: &Scene) -> Vec<KeyRange> {
    if settings.ranges.is_empty() {
        default_ranges(base)
    } else {
        settings.ranges.clone()
    }
}

/// A built fast model and what it was built for.
pub struct BuiltFastModel {
    pub model: Arc<FastModel>,
    pub ranges: Vec<KeyRange>,
    pub overrides: ForwardOverrides,
    pub build_s: f64,
}

/// Build the fast model of `base` on the job's thread (progress, cancel).
pub fn build(
    base: Scene,
    settings: FastModelSettings,
    job: &JobContext,
) -> Result<BuiltFastModel, String> {
    let clock = Instant::now();
    let ranges = ranges_for(&settings, &base);
    job.report(0.0, "fast model: training scenes");
    let training = training_scenes(&base, &ranges, settings.training_interior)
        .map_err(|e| format!("the fast model's box is refused: {e}"))?;
    let request = ForwardRequest {
        scene: base,
        scene_dir: None,
        mesh: None,
        overrides: settings.overrides.clone(),
        model: ModelKind::Full,
    };
    job.report(0.01, "fast model: Krylov sequences and training");
    let model = FastModel::build(
        &request,
        &training,
        &settings.options,
        &job.run_control(0.01, 1.0),
    )
    .map_err(|e| {
        if job.is_cancelled() {
            "cancelled".to_string()
        } else {
            e.to_string()
        }
    })?;
    Ok(BuiltFastModel {
        model: Arc::new(model),
        ranges,
        overrides: settings.overrides,
        build_s: clock.elapsed().as_secs_f64(),
    })
}

/// `scene` with every value the fast model represents set to a fixed
/// value, so two scenes that differ only in those compare equal.
pub fn strip_fast(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.name = String::new();
    s.description = String::new();
    s.zonules.youngs_modulus = Quantity::from_si(0.0);
    s.zonules.pretension = Quantity::from_si(0.0);
    for p in &mut s.damping.points {
        p.time = Quantity::from_si(0.0);
        p.value = Quantity::from_si(0.0);
    }
    s.effects.stage_overshoot = Quantity::from_si(0.0);
    s.effects.stage_overshoot_frequency = Quantity::from_si(0.0);
    s.effects.stage_overshoot_damping_ratio = 0.0;
    s.effects.globe_natural_frequency = Quantity::from_si(0.0);
    s.effects.globe_damping_ratio = 0.0;
    s
}

/// Why the fast model of `base` cannot run `scene`, if it cannot.
pub fn mismatch(base: &Scene, scene: &Scene) -> Option<String> {
    (strip_fast(base) != strip_fast(scene)).then(|| {
        "the scene changed in a value the fast model does not represent (geometry, materials, rotation, …): rebuild it".to_string()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use overshoot_core::scene::keys::set_si;

    #[test]
    fn only_values_outside_the_fast_model_need_a_rebuild() {
        let base = Scene::porcine_default();
        let modulus = set_si(&base, "zonules.youngs_modulus", 50e3).unwrap();
        assert_eq!(mismatch(&base, &modulus), None);
        let thick = set_si(&base, "geometry.lens_thickness", 7.0e-3).unwrap();
        assert!(mismatch(&base, &thick).is_some());
    }

    #[test]
    fn the_default_box_holds_the_baseline_and_the_fast_terms() {
        let ranges = default_ranges(&Scene::porcine_default());
        let keys: Vec<&str> = ranges.iter().map(|r| r.key.as_str()).collect();
        for k in [
            "zonules.youngs_modulus",
            "damping.points[1].value",
            "effects.stage_overshoot",
            "effects.globe_natural_frequency",
            "zonules.pretension",
        ] {
            assert!(keys.contains(&k), "{k} missing from {keys:?}");
        }
        assert!(ranges.iter().all(|r| r.lo_si < r.hi_si));
    }
}
