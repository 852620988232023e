//! Fitting a scene to overshoot features with their σ (e.g. the study's
//! Table 2: Y_peak, t½, t¼) instead of a recorded trace.
//!
//! The model's features are computed the way a recording's are: the
//! exact-optics Δx_P4−P1 the camera would record (exposure-averaged pose
//! at each frame of the scene's camera, on the stop axis from 50 ms
//! before the stop to the end of the run), then `signal::compute_features`
//! with its defaults and the stop as reference. `Y_peak` is put into the
//! target's sign convention (`feature_target`). The widths and `Y_peak`
//! (taken against the settled baseline) do not depend on the stop-time
//! or Δx offsets, so no nuisance parameters are fitted.
//!
//! The model is chosen as for a trace fit (`scene_fit::choose_engine`:
//! the fast parametric model when it represents every key), and the
//! closing full FE run at the optimum reports the full model's features
//! and its history deviation; above `refine_above` the fit is refined on
//! the full model (LM from the optimum).

use std::time::Instant;

use serde::Serialize;

use crate::fsi::from_scene::trapezoid_profile;
use crate::fsi::reduced::parametric::{ParametricBuild, ParametricOptions};
use crate::model::ForwardOverrides;
use crate::progress::Progress;
use crate::scene::Scene;
use crate::signal::{FeatureParams, Trace, compute_features};

use super::feature_target::{FeatureName, FeatureTarget};
use super::model::{FitModel, FitModelError};
use super::param::ParamSpec;
use super::report::FitReport;
use super::run::{FitOptions, fit};
use super::scene_fit::{
    EngineChoice, FullModelCheck, SceneFitError, choose_engine_for, fast_full_deviation, refit_from,
};
use super::scene_model::{Engine, EvaluationTimes, SceneTraceModel};
use super::target::Target;

/// The scene → features map a features fit drives (see the module doc).
pub struct SceneFeatureModel {
    trace: SceneTraceModel,
    times_from_stop_s: Vec<f64>,
    names: Vec<FeatureName>,
    /// From this project's Δx sign to the target's (Y_peak only).
    y_peak_factor: f64,
    params: FeatureParams,
}

/// The camera frames of `scene` on the stop axis, from 50 ms before the
/// stop (or the start of the rotation, if later) to the end of the run
/// less one exposure: the crossings of a width lie on both sides of the
/// peak, the earlier one in the deceleration.
fn frame_times(scene: &Scene, overrides: &ForwardOverrides) -> Vec<f64> {
    let fps = scene.camera.frame_rate.si();
    let exposure = scene.camera.exposure.si();
    let t_stop = trapezoid_profile(&scene.rotation).map_or(0.0, |p| p.end_s());
    let after = overrides
        .end_s
        .map_or(scene.simulation.settle_duration.si(), |e| e - t_stop)
        - exposure;
    let before = (t_stop - exposure).clamp(0.0, 0.050);
    let (first, last) = ((-before * fps).ceil() as i64, (after * fps).floor() as i64);
    (first..=last).map(|k| k as f64 / fps).collect()
}

impl SceneFeatureModel {
    /// The features of `target` for the scene keys `keys` on `engine`.
    pub fn new(
        scene: &Scene,
        scene_dir: Option<std::path::PathBuf>,
        keys: Vec<String>,
        engine: Engine,
        target: &FeatureTarget,
        overrides: &ForwardOverrides,
    ) -> Result<Self, SceneFitError> {
        let times = frame_times(scene, overrides);
        let trace = SceneTraceModel::new(
            scene.clone(),
            scene_dir,
            keys,
            engine,
            times.clone(),
            scene.camera.exposure.si(),
        )?;
        Ok(Self {
            trace,
            times_from_stop_s: times,
            names: target.features.iter().map(|f| f.name).collect(),
            y_peak_factor: target.sign.factor(),
            params: FeatureParams::default(),
        })
    }

    /// The targeted features at `x_si` in the target's sign (NaN where the
    /// trace has none), and the largest |tilt| of the motion (deg).
    pub fn features_at(&self, x_si: &[f64]) -> Result<(Vec<f64>, f64), FitModelError> {
        let (dx_mm, motion) = self
            .trace
            .predict(x_si)
            .map_err(|e| FitModelError::Failed {
                reason: e.to_string(),
            })?;
        let tilt = motion.tilt_deg.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        // frames far from the stop may show no pattern (the globe still
        // turned away): the trace starts after the last such frame before
        // the stop, as a recording's usable part would
        let stop = self
            .times_from_stop_s
            .partition_point(|&t| t < 0.0)
            .min(dx_mm.len());
        let first = dx_mm[..stop]
            .iter()
            .rposition(|v| !v.is_finite())
            .map_or(0, |i| i + 1);
        let trace = Trace::new(
            self.times_from_stop_s[first..].to_vec(),
            dx_mm[first..].to_vec(),
        )
        .map_err(|e| FitModelError::Failed {
            reason: e.to_string(),
        })?;
        let values = match compute_features(&trace, Some(0.0), &self.params) {
            Ok(f) => self
                .names
                .iter()
                .map(|n| {
                    let v = n.of(&f).unwrap_or(f64::NAN);
                    if *n == FeatureName::YPeak {
                        v * self.y_peak_factor
                    } else {
                        v
                    }
                })
                .collect(),
            Err(_) => vec![f64::NAN; self.names.len()],
        };
        Ok((values, tilt))
    }

    pub fn trace_model(&self) -> &SceneTraceModel {
        &self.trace
    }
}

impl FitModel for SceneFeatureModel {
    fn n_outputs(&self) -> usize {
        self.names.len()
    }

    /// A feature the trace does not have (no quarter-depth crossing, no
    /// ringing, ...) fails the point: the search treats it as a rejected
    /// step, and the report names the feature if it happens at the start.
    fn evaluate(&self, x_si: &[f64], out: &mut [f64]) -> Result<(), FitModelError> {
        let (values, _) = self.features_at(x_si)?;
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(FitModelError::Failed {
                reason: format!(
                    "the model's trace has no {} at this point",
                    self.names[i].label()
                ),
            });
        }
        out.copy_from_slice(&values);
        Ok(())
    }
}

/// What to fit.
pub struct FeatureFitRequest {
    pub scene: Scene,
    pub scene_dir: Option<std::path::PathBuf>,
    /// Scene keys only (no nuisance parameters: see the module doc).
    pub params: Vec<ParamSpec>,
    pub target: FeatureTarget,
    pub overrides: ForwardOverrides,
    pub allow_fast: bool,
    pub refine_above: f64,
    pub full_check: bool,
    pub options: FitOptions,
    pub fast_options: ParametricOptions,
}

/// One feature: the target, the model before and after, the full model.
#[derive(Clone, Debug, Serialize)]
pub struct FeatureRow {
    pub name: &'static str,
    pub unit: &'static str,
    pub target: f64,
    pub sigma: f64,
    /// At the scene's own values (the fit's start).
    pub before: f64,
    pub fitted: f64,
    /// `100 (fitted − target)/|target|`.
    pub error_pct: f64,
    /// The full FE model's value at the optimum (with the closing check).
    pub full_model: Option<f64>,
}

/// Everything a features fit produced.
#[derive(Clone, Debug, Serialize)]
pub struct FeatureFitResult {
    pub report: FitReport,
    pub model: String,
    pub full_model_reason: Option<String>,
    pub fast_build: Option<ParametricBuild>,
    pub full_model_check: Option<FullModelCheck>,
    pub features: Vec<FeatureRow>,
    /// Largest |lens tilt| of the fitted motion (deg): the study's eq. 4
    /// was fitted over ±4°.
    pub max_tilt_deg: f64,
    pub source: String,
    pub sign_convention: super::feature_target::SignConvention,
    #[serde(skip)]
    pub fitted_scene: Scene,
    pub evaluation_times: EvaluationTimes,
    pub wall_s: f64,
}

/// A features evaluation outside the fit's search failed at `x_si`.
fn failed(x_si: &[f64]) -> impl FnOnce(FitModelError) -> SceneFitError + '_ {
    move |source| {
        SceneFitError::Fit(super::run::FitError::StartFailed {
            x_si: x_si.to_vec(),
            source,
        })
    }
}

/// Refuses a nuisance parameter: a features fit has none.
fn check_no_nuisance(request: &FeatureFitRequest) -> Result<(), SceneFitError> {
    match request.params.iter().find(|p| p.nuisance) {
        Some(p) => Err(SceneFitError::BadParam {
            key: p.key.clone(),
            reason: "a features fit has no nuisance parameters".into(),
        }),
        None => Ok(()),
    }
}

/// Runs the features fit of `request` (see the module doc): chooses and
/// builds its model, then [`fit_features_with`].
pub fn fit_features(
    request: &FeatureFitRequest,
    progress: &Progress,
) -> Result<FeatureFitResult, SceneFitError> {
    let clock = Instant::now();
    check_no_nuisance(request)?;
    let choice = choose_engine_for(
        &request.scene,
        request.scene_dir.clone(),
        &request.params,
        &request.overrides,
        request.allow_fast,
        &request.fast_options,
        progress,
    )?;
    let mut result = fit_features_with(request, choice, progress)?;
    result.wall_s = clock.elapsed().as_secs_f64();
    Ok(result)
}

/// The features fit of `request` on a model already chosen (e.g. the
/// lab's fast model, built for a box that holds the fit's); `wall_s`
/// counts from here.
pub fn fit_features_with(
    request: &FeatureFitRequest,
    choice: EngineChoice,
    progress: &Progress,
) -> Result<FeatureFitResult, SceneFitError> {
    let clock = Instant::now();
    check_no_nuisance(request)?;
    let labels: Vec<&str> = request
        .target
        .features
        .iter()
        .map(|f| f.name.label())
        .collect();
    let values: Vec<f64> = request.target.features.iter().map(|f| f.value).collect();
    let sigma: Vec<f64> = request.target.features.iter().map(|f| f.sigma).collect();
    let target = Target::features(&labels, &values, &sigma)?;
    let EngineChoice {
        engine,
        full_model_reason,
        fast_build,
    } = choice;
    let is_fast = matches!(engine, Engine::Fast(_));
    let keys: Vec<String> = request.params.iter().map(|p| p.key.clone()).collect();
    let model = SceneFeatureModel::new(
        &request.scene,
        request.scene_dir.clone(),
        keys.clone(),
        engine,
        &request.target,
        &request.overrides,
    )?;
    let start: Vec<f64> = request.params.iter().map(|p| p.start_si).collect();
    let (before, _) = model.features_at(&start).map_err(failed(&start))?;
    progress.report(0.1, "fitting the features");
    let mut report = fit(&model, &target, &request.params, &request.options, progress)?;
    let mut label = if is_fast { "fast" } else { "full" }.to_string();
    let mut check = None;
    let mut full_values = None;
    let mut refined = None;
    if is_fast && request.full_check {
        progress.report(0.9, "closing full FE run at the optimum");
        let c = Instant::now();
        let (worst, deviation) = fast_full_deviation(
            model.trace_model(),
            &report.x_si,
            request.scene_dir.clone(),
            &request.overrides,
        )?;
        let full_model = SceneFeatureModel::new(
            &request.scene,
            request.scene_dir.clone(),
            keys.clone(),
            Engine::Full(request.overrides.clone()),
            &request.target,
            &request.overrides,
        )?;
        let refine = worst.is_nan() || worst > request.refine_above;
        if refine {
            progress.report(0.92, "refining with the full model");
            report = refit_from(
                &full_model,
                &target,
                &request.params,
                &report.x_si,
                &request.options,
                progress,
            )?;
            label = "full (refined from the fast optimum)".into();
        }
        full_values = Some(
            full_model
                .features_at(&report.x_si)
                .map_err(failed(&report.x_si))?
                .0,
        );
        if refine {
            refined = Some(full_model);
        }
        check = Some(FullModelCheck {
            history_deviation: worst,
            deviation,
            refined: refine,
            // the space mapping is done for trace fits only
            space_mapping: None,
            full_run_s: f64::NAN, // not timed apart here
            wall_s: c.elapsed().as_secs_f64(),
        });
    }
    let last = refined.as_ref().unwrap_or(&model);
    let (fitted, max_tilt_deg) = last
        .features_at(&report.x_si)
        .map_err(failed(&report.x_si))?;
    let features = request
        .target
        .features
        .iter()
        .enumerate()
        .map(|(i, f)| FeatureRow {
            name: f.name.label(),
            unit: f.name.unit(),
            target: f.value,
            sigma: f.sigma,
            before: before[i],
            fitted: fitted[i],
            error_pct: 100.0 * (fitted[i] - f.value) / f.value.abs(),
            full_model: full_values.as_ref().map(|v| v[i]),
        })
        .collect();
    Ok(FeatureFitResult {
        fitted_scene: last.trace_model().scene_at(&report.x_si)?,
        evaluation_times: last.trace_model().times(),
        report,
        model: label,
        full_model_reason,
        fast_build,
        full_model_check: check,
        features,
        max_tilt_deg,
        source: request.target.source.clone(),
        sign_convention: request.target.sign,
        wall_s: clock.elapsed().as_secs_f64(),
    })
}
