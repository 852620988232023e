//! Fitting a scene to a recorded Δx trace: parameter checks against the
//! scene, the choice of model (the fast parametric model when every scene
//! key is one it represents, else the full FE model), the fit, and the
//! closing full FE run at the optimum.
//!
//! The closing check compares the fast model's motion at the optimum with
//! the full model's as the camera sees it (`study::history_deviation`,
//! largest of decentration, tilt and the eq. 4 proxy); above
//! [`SceneFitRequest::refine_above`] the fit is refined with the full
//! model from the optimum (LM only, no global stage); within it, and when
//! [`SceneFitRequest::space_mapping`] is on, the fast model is corrected
//! by the full model's motion at the optimum and the fit repeated on it
//! (`fit::space_mapping`: one or two more full runs), so the fast model's
//! own small deviation no longer biases the values or hides from the
//! intervals.

use std::time::Instant;

use serde::Serialize;

use crate::fsi::reduced::parametric::{ParametricBuild, ParametricOptions};
use crate::model::fast::{KeyRange, training_scenes};
use crate::model::{
    FastModel, ForwardOverrides, ForwardRequest, ModelError, Motion, fast_supports,
};
use crate::progress::Progress;
use crate::scene::Scene;
use crate::scene::keys::{get_si, set_si};
use crate::study::history_deviation::{CameraSampling, HistoryDeviation, pose_deviation};

use super::model::FitModel;
use super::param::{ParamSpec, Scale};
use super::report::FitReport;
use super::run::{FitError, FitOptions, fit};
use super::scene_model::{
    BASELINE_KEY, Engine, EvaluationTimes, STOP_OFFSET_KEY, SceneTraceModel, full_motion,
};
use super::space_mapping::{
    CONVERGED_SHIFT_STDERR, MAX_FULL_RUNS, MotionDefect, SpaceMapping, SpaceMappingStep,
    shift_scales,
};
use super::target::{Target, TargetError};

/// A recorded Δx trace on the stop axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordedTarget {
    /// Sample times relative to the recording's stop estimate (s).
    pub times_from_stop_s: Vec<f64>,
    /// Δx_P4−P1 (mm); NaN = rejected frame.
    pub dx_mm: Vec<f64>,
    /// Standard error per sample (mm).
    pub sigma_mm: Vec<f64>,
    /// x of the P1 circle centre (mm at the eye, image x scaled) at the
    /// same samples, NaN where P1 was not found; empty when the source
    /// has no P1 track. The diagnosis fits it as the P1/globe channel.
    pub p1_mm: Vec<f64>,
    /// Exposure of a frame (s).
    pub exposure_s: f64,
    /// Where it came from (for reports).
    pub source: String,
}

/// What to fit.
pub struct SceneFitRequest {
    pub scene: Scene,
    pub scene_dir: Option<std::path::PathBuf>,
    pub params: Vec<ParamSpec>,
    pub target: RecordedTarget,
    /// Keep samples with τ in this window (s, stop axis).
    pub window_s: Option<(f64, f64)>,
    /// Preset, Δt, end time of the model runs.
    pub overrides: ForwardOverrides,
    /// `false` forces the full model.
    pub allow_fast: bool,
    /// Refine with the full model when the closing check exceeds this.
    pub refine_above: f64,
    /// `false`: no closing full run (the report says so).
    pub full_check: bool,
    /// After a closing check within `refine_above`: correct the fast model
    /// by the full model's motion and refit (`fit::space_mapping`).
    pub space_mapping: bool,
    pub options: FitOptions,
    /// How the fast model is built (when it is used).
    pub fast_options: ParametricOptions,
}

/// The closing full FE run at the optimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FullModelCheck {
    /// Largest camera-sampled deviation of the fast from the full motion.
    pub history_deviation: f64,
    pub deviation: Option<HistoryDeviation>,
    /// Whether the fit was then refined with the full model.
    pub refined: bool,
    /// The output space mapping that corrected the fast model when it
    /// was close enough not to need the full refinement.
    pub space_mapping: Option<SpaceMapping>,
    /// The closing full run alone (s); `wall_s` adds the refinement or
    /// the space mapping.
    pub full_run_s: f64,
    pub wall_s: f64,
}

/// Everything a fit produced.
#[derive(Clone, Debug, Serialize)]
pub struct SceneFitResult {
    pub report: FitReport,
    /// "fast" or "full" (the model the reported optimum comes from).
    pub model: String,
    /// Why the full model was used, when it was.
    pub full_model_reason: Option<String>,
    pub fast_build: Option<ParametricBuild>,
    pub full_model_check: Option<FullModelCheck>,
    /// The fast model's fit, when the closing check replaced it (by the
    /// full refinement or the space mapping): `report` is then the later fit.
    pub fast_report: Option<FitReport>,
    #[serde(skip)]
    pub fitted_scene: Scene,
    /// Samples used (stop axis), data, σ, the fitted trace.
    pub times_from_stop_s: Vec<f64>,
    pub data_mm: Vec<f64>,
    pub sigma_mm: Vec<f64>,
    pub fitted_mm: Vec<f64>,
    /// The evaluations of the fit's model (the refining or corrected
    /// model's when the closing check replaced the fit), with their time
    /// split into motion and optics.
    pub evaluation_times: EvaluationTimes,
    /// The same for the first model's fit alone (before the closing check).
    pub first_evaluation_times: EvaluationTimes,
    pub wall_s: f64,
}

/// Why a scene fit could not run.
#[derive(Debug, thiserror::Error)]
pub enum SceneFitError {
    #[error("--param {key}: {reason}")]
    BadParam { key: String, reason: String },
    #[error("target: {0}")]
    Target(#[from] TargetError),
    #[error("model: {0}")]
    Model(#[from] ModelError),
    #[error("fit: {0}")]
    Fit(#[from] FitError),
}

/// Checks every parameter against the scene: the key exists and holds a
/// number, and both bounds give a valid scene.
fn check_params(scene: &Scene, params: &[ParamSpec]) -> Result<Vec<ParamSpec>, SceneFitError> {
    let mut out = Vec::new();
    for p in params {
        let bad = |reason: String| SceneFitError::BadParam {
            key: p.key.clone(),
            reason,
        };
        if p.key == STOP_OFFSET_KEY || p.key == BASELINE_KEY {
            let mut q = p.clone();
            q.nuisance = true;
            out.push(q);
            continue;
        }
        get_si(scene, &p.key).map_err(|e| bad(e.to_string()))?;
        for v in [p.lo_si, p.hi_si] {
            set_si(scene, &p.key, v).map_err(|e| bad(format!("bound {v} (SI) is refused: {e}")))?;
        }
        out.push(p.clone());
    }
    Ok(out)
}

/// The model a fit runs on, and why.
pub struct EngineChoice {
    pub engine: Engine,
    /// Why the full model was chosen, when it was.
    pub full_model_reason: Option<String>,
    pub fast_build: Option<ParametricBuild>,
}

impl EngineChoice {
    /// A fit on an already built fast model (the lab's, a test's), its
    /// build record kept for the report.
    pub fn on_fast_model(fast: std::sync::Arc<FastModel>) -> Self {
        Self {
            fast_build: Some(fast.parametric().build.clone()),
            engine: Engine::Fast(fast),
            full_model_reason: None,
        }
    }
}

/// The fit's parameters checked against the scene, and its target
/// windowed: the parts of [`fit_scene`] before the model.
fn checked_inputs(request: &SceneFitRequest) -> Result<(Vec<ParamSpec>, Target), SceneFitError> {
    let params = check_params(&request.scene, &request.params)?;
    let t = &request.target;
    let mut target = Target::trace(&t.times_from_stop_s, &t.dx_mm, &t.sigma_mm)?;
    if let Some((a, b)) = request.window_s {
        target = target.window(a, b)?;
    }
    Ok((params, target))
}

/// Chooses (and builds) the model of `request`: the fast parametric model
/// for the box of its scene keys when it represents every one of them
/// and `allow_fast`, else the full FE model (with the reason).
pub fn choose_engine(
    request: &SceneFitRequest,
    progress: &Progress,
) -> Result<EngineChoice, SceneFitError> {
    choose_engine_for(
        &request.scene,
        request.scene_dir.clone(),
        &request.params,
        &request.overrides,
        request.allow_fast,
        &request.fast_options,
        progress,
    )
}

/// [`choose_engine`] for a fit of `params` of `scene` with any target.
pub fn choose_engine_for(
    scene: &Scene,
    scene_dir: Option<std::path::PathBuf>,
    params: &[ParamSpec],
    overrides: &ForwardOverrides,
    allow_fast: bool,
    fast_options: &ParametricOptions,
    progress: &Progress,
) -> Result<EngineChoice, SceneFitError> {
    let params = check_params(scene, params)?;
    let scene_keys: Vec<&ParamSpec> = params.iter().filter(|p| !p.nuisance).collect();
    let unsupported: Vec<&str> = scene_keys
        .iter()
        .filter(|p| !fast_supports(&p.key))
        .map(|p| p.key.as_str())
        .collect();
    let full = |reason: String| EngineChoice {
        engine: Engine::Full(overrides.clone()),
        full_model_reason: Some(reason),
        fast_build: None,
    };
    if !allow_fast {
        return Ok(full("the fast model was switched off".to_string()));
    }
    if !unsupported.is_empty() {
        return Ok(full(format!(
            "the fast model does not represent {}",
            unsupported.join(", ")
        )));
    }
    progress.report(0.0, "building the fast model");
    let base_request = ForwardRequest {
        scene: scene.clone(),
        scene_dir,
        mesh: None,
        overrides: overrides.clone(),
        model: crate::model::ModelKind::Full,
    };
    let ranges: Vec<KeyRange> = scene_keys
        .iter()
        .map(|p| KeyRange {
            key: p.key.clone(),
            lo_si: p.lo_si,
            hi_si: p.hi_si,
            log: p.scale == Scale::Log,
        })
        .collect();
    let training = training_scenes(scene, &ranges, 2 + 2 * ranges.len()).map_err(|e| {
        SceneFitError::BadParam {
            key: e.to_string(),
            reason: "while making the training scenes".into(),
        }
    })?;
    let fast = FastModel::build(
        &base_request,
        &training,
        fast_options,
        &crate::fsi::NoControl,
    )?;
    Ok(EngineChoice::on_fast_model(std::sync::Arc::new(fast)))
}

/// Runs the fit of `request` (see the module doc).
pub fn fit_scene(
    request: &SceneFitRequest,
    progress: &Progress,
) -> Result<SceneFitResult, SceneFitError> {
    let clock = Instant::now();
    checked_inputs(request)?;
    let choice = choose_engine(request, progress)?;
    let mut result = fit_scene_with(request, choice, progress)?;
    result.wall_s = clock.elapsed().as_secs_f64();
    Ok(result)
}

/// The fit of `request` on a model already chosen ([`choose_engine`]);
/// `wall_s` of the result counts from here.
pub fn fit_scene_with(
    request: &SceneFitRequest,
    choice: EngineChoice,
    progress: &Progress,
) -> Result<SceneFitResult, SceneFitError> {
    let clock = Instant::now();
    let (params, target) = checked_inputs(request)?;
    let t = &request.target;
    let times: Vec<f64> = target.times_s().expect("a trace target").to_vec();
    let keys: Vec<String> = params.iter().map(|p| p.key.clone()).collect();
    let EngineChoice {
        engine,
        full_model_reason,
        fast_build,
    } = choice;
    let is_fast = matches!(engine, Engine::Fast(_));
    let model = SceneTraceModel::new(
        request.scene.clone(),
        request.scene_dir.clone(),
        keys.clone(),
        engine,
        times.clone(),
        t.exposure_s,
    )?;
    progress.report(0.1, "fitting");
    let mut report = fit(&model, &target, &params, &request.options, progress)?;
    let mut model_label = if is_fast { "fast" } else { "full" }.to_string();
    let mut check = None;
    let mut refined_model = None;
    let mut fast_report = None;
    let first_evaluation_times = model.times();
    if is_fast && request.full_check {
        progress.report(0.9, "closing full FE run at the optimum");
        let c = Instant::now();
        let scene0 = model.scene_at(&report.x_si)?;
        let fast0 = model.engine_motion_of(&scene0)?;
        let full0 = full_motion(&scene0, request.scene_dir.clone(), &request.overrides)?;
        let full_run_s = c.elapsed().as_secs_f64();
        let (worst, deviation) = camera_deviation(&fast0, &full0);
        // NaN (no comparison possible) refines too
        let refine = worst.is_nan() || worst > request.refine_above;
        let mut mapping = None;
        if refine || request.space_mapping {
            fast_report = Some(report.clone());
        }
        if refine {
            progress.report(0.92, "refining with the full model");
            let full_model = SceneTraceModel::new(
                request.scene.clone(),
                request.scene_dir.clone(),
                keys.clone(),
                Engine::Full(request.overrides.clone()),
                times.clone(),
                t.exposure_s,
            )?;
            report = refit_from(
                &full_model,
                &target,
                &params,
                &report.x_si,
                &request.options,
                progress,
            )?;
            model_label = "full (refined from the fast optimum)".into();
            refined_model = Some(full_model);
        } else if request.space_mapping {
            progress.report(0.92, "correcting the fast model by the full model");
            let corrected_of = |defect: MotionDefect| {
                SceneTraceModel::new(
                    request.scene.clone(),
                    request.scene_dir.clone(),
                    keys.clone(),
                    model.engine().clone(),
                    times.clone(),
                    t.exposure_s,
                )
                .map(|m| m.with_motion_correction(defect))
            };
            let keys_of_params: Vec<String> = params.iter().map(|p| p.key.clone()).collect();
            let scales = shift_scales(&report, &keys_of_params);
            let mapped = space_map(
                &corrected_of,
                request,
                &target,
                &params,
                (&report.x_si, &scales),
                (&full0, &fast0),
                progress,
            )?;
            report = mapped.report;
            mapping = Some(mapped.record);
            model_label = "fast, corrected by the full model (space mapping)".into();
            refined_model = Some(mapped.model);
        }
        check = Some(FullModelCheck {
            history_deviation: worst,
            deviation,
            refined: refine,
            space_mapping: mapping,
            full_run_s,
            wall_s: c.elapsed().as_secs_f64(),
        });
    }
    let last = refined_model.as_ref().unwrap_or(&model);
    let fitted_scene = last.scene_at(&report.x_si)?;
    let evaluation_times = last.times();
    let (fitted_mm, _) = last.predict(&report.x_si)?;
    Ok(SceneFitResult {
        report,
        model: model_label,
        full_model_reason,
        fast_build,
        full_model_check: check,
        fast_report,
        fitted_scene,
        times_from_stop_s: times,
        data_mm: target.values().to_vec(),
        sigma_mm: target.sigma().to_vec(),
        fitted_mm,
        evaluation_times,
        first_evaluation_times,
        wall_s: clock.elapsed().as_secs_f64(),
    })
}

/// The closing check's comparison: the largest camera-sampled deviation
/// (decentration, tilt, the eq. 4 proxy) of `model`'s motion at `x_si`
/// from the full FE model's, NaN when they cannot be compared.
pub(super) fn fast_full_deviation(
    model: &SceneTraceModel,
    x_si: &[f64],
    scene_dir: Option<std::path::PathBuf>,
    overrides: &ForwardOverrides,
) -> Result<(f64, Option<HistoryDeviation>), SceneFitError> {
    let scene = model.scene_at(x_si)?;
    let fast_motion = model.motion_of(&scene)?;
    let full = full_motion(&scene, scene_dir, overrides)?;
    Ok(camera_deviation(&fast_motion, &full))
}

/// The largest camera-sampled deviation (decentration, tilt, the eq. 4
/// proxy) of `motion` from `full`, NaN when they cannot be compared.
fn camera_deviation(motion: &Motion, full: &Motion) -> (f64, Option<HistoryDeviation>) {
    let deviation = pose_deviation(
        &motion.lens_poses(),
        &full.lens_poses(),
        CameraSampling::default(),
    );
    let worst = deviation.map_or(f64::NAN, |d| {
        d.dec_camera.max(d.tilt_camera).max(d.eq4_camera)
    });
    (worst, deviation)
}

/// What [`space_map`] gives: the fit on the corrected model, its record
/// and the model.
struct Mapped {
    report: FitReport,
    record: SpaceMapping,
    model: SceneTraceModel,
}

/// Output space mapping from the fast optimum `x0`, each parameter's move
/// counted in its `scales` (`space_mapping::shift_scales`):
/// LM on the fast model corrected by the full model's motion at the last
/// full run, a new full run where LM moved by more than
/// [`CONVERGED_SHIFT_STDERR`], at most [`MAX_FULL_RUNS`] full runs in
/// all; then the fit with the request's profiles on the last corrected
/// model.
fn space_map(
    corrected_of: &dyn Fn(MotionDefect) -> Result<SceneTraceModel, ModelError>,
    request: &SceneFitRequest,
    target: &Target,
    params: &[ParamSpec],
    (x0, scales): (&[f64], &[f64]),
    (full0, fast0): (&Motion, &Motion),
    progress: &Progress,
) -> Result<Mapped, SceneFitError> {
    let mut defect = MotionDefect::between(full0, fast0);
    let mut x = x0.to_vec();
    let mut steps = Vec::new();
    let mut full_runs = 1;
    let converged = loop {
        let corrected = corrected_of(defect.clone())?;
        let r = refit_from(&corrected, target, params, &x, &request.options, progress)?;
        let shift = scales
            .iter()
            .zip(x.iter().zip(&r.x_si))
            .map(|(se, (a, b))| {
                // a parameter without a scale never counts as settled
                (b - a).abs() / se
            })
            .fold(
                0.0f64,
                |m, s| if s.is_nan() { f64::INFINITY } else { m.max(s) },
            );
        x = r.x_si.clone();
        if shift < CONVERGED_SHIFT_STDERR || full_runs >= MAX_FULL_RUNS {
            steps.push(SpaceMappingStep {
                x_si: x.clone(),
                max_shift_stderr: shift,
                corrected_deviation: None,
            });
            break shift < CONVERGED_SHIFT_STDERR;
        }
        let scene = corrected.scene_at(&x)?;
        let fast = corrected.engine_motion_of(&scene)?;
        let full = full_motion(&scene, request.scene_dir.clone(), &request.overrides)?;
        full_runs += 1;
        steps.push(SpaceMappingStep {
            x_si: x.clone(),
            max_shift_stderr: shift,
            corrected_deviation: Some(camera_deviation(&defect.apply(&fast), &full).0),
        });
        defect = MotionDefect::between(&full, &fast);
    };
    let (dec, tilt) = defect.peak();
    let model = corrected_of(defect)?;
    let options = FitOptions {
        global: None,
        ..request.options.clone()
    };
    let report = fit(&model, target, &started_at(params, &x)?, &options, progress)?;
    Ok(Mapped {
        report,
        record: SpaceMapping {
            steps,
            full_runs,
            converged,
            last_defect_dec_mm: dec,
            last_defect_tilt_deg: tilt,
        },
        model,
    })
}

/// The refinement after a failed closing check: LM only (no global stage,
/// no profiles) on `model` from `x_si`.
pub(super) fn refit_from(
    model: &dyn FitModel,
    target: &Target,
    params: &[ParamSpec],
    x_si: &[f64],
    options: &FitOptions,
    progress: &Progress,
) -> Result<FitReport, SceneFitError> {
    let options = FitOptions {
        global: None,
        profile: false,
        ..options.clone()
    };
    Ok(fit(
        model,
        target,
        &started_at(params, x_si)?,
        &options,
        progress,
    )?)
}

/// `params` with their starts at `x_si` (a point of their boxes).
fn started_at(params: &[ParamSpec], x_si: &[f64]) -> Result<Vec<ParamSpec>, SceneFitError> {
    params
        .iter()
        .zip(x_si)
        .map(|(p, &x)| p.clone().with_start(x))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| SceneFitError::BadParam {
            key: "start".into(),
            reason: e.to_string(),
        })
}
