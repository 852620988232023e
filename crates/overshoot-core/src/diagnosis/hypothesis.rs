//! One hypothesis of a diagnosis: the baseline model, or the baseline with
//! one or two effect terms freed, fitted to a recorded trace on the fast
//! model; and the same model's gap on a held-out recording (its physical
//! values fixed, only the nuisances refitted).

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Serialize;

use crate::fit::param::lookup_unit;
use crate::fit::scene_fit::RecordedTarget;
use crate::fit::scene_model::{BASELINE_KEY, Engine, STOP_OFFSET_KEY, SceneTraceModel};
use crate::fit::{FitOptions, FitReport, ParamSpec, Target, fit};
use crate::model::FastModel;
use crate::model::effects::EffectTerm;
use crate::progress::Progress;
use crate::scene::Scene;
use crate::scene::keys::{set_si, si_unit};

use super::DiagnosisError;

/// The nuisance parameters every hypothesis fits.
pub fn nuisances() -> Vec<ParamSpec> {
    vec![
        ParamSpec::parse(&format!("{STOP_OFFSET_KEY}=-3ms..3ms"))
            .expect("a valid spec")
            .nuisance(),
        ParamSpec::parse(&format!("{BASELINE_KEY}=-0.5mm..0.5mm"))
            .expect("a valid spec")
            .nuisance(),
    ]
}

/// The fit parameters of `term` for `base` (registry bounds).
pub fn term_specs(term: &EffectTerm, base: &Scene) -> Result<Vec<ParamSpec>, DiagnosisError> {
    term.params
        .iter()
        .map(|p| {
            let (lo, hi) = p.bounds_si(base).map_err(|reason| DiagnosisError::Term {
                name: term.name.into(),
                reason,
            })?;
            let scale = if p.log && lo > 0.0 { "log" } else { "linear" };
            // the SI unit of the scene's quantity, so reports carry it
            let unit = si_unit(base, p.key).unwrap_or("");
            let unit = match lookup_unit(unit) {
                Some(_) if !unit.is_empty() => format!(" {unit}"),
                _ => String::new(),
            };
            ParamSpec::parse(&format!("{}={lo:e}..{hi:e}{unit},{scale}", p.key)).map_err(|e| {
                DiagnosisError::Term {
                    name: term.name.into(),
                    reason: e.to_string(),
                }
            })
        })
        .collect()
}

/// A fitted hypothesis.
pub struct Fitted {
    pub report: FitReport,
    /// The scene at the optimum (nuisances apart).
    pub scene: Scene,
    /// The optimum's nuisances (stop offset s, baseline m).
    pub stop_offset_s: f64,
    pub baseline_m: f64,
    /// Model Δx at the target's samples (mm).
    pub prediction_mm: Vec<f64>,
}

/// Fits `params` (scene keys and nuisances) of `base` to `target` on the
/// fast model.
pub fn fit_hypothesis(
    base: &Scene,
    fast: &Arc<FastModel>,
    params: &[ParamSpec],
    target: &Target,
    exposure_s: f64,
    options: &FitOptions,
    progress: &Progress,
) -> Result<Fitted, DiagnosisError> {
    let times = target.times_s().expect("a trace target").to_vec();
    let keys: Vec<String> = params.iter().map(|p| p.key.clone()).collect();
    let model = SceneTraceModel::new(
        base.clone(),
        None,
        keys,
        Engine::Fast(fast.clone()),
        times,
        exposure_s,
    )?;
    let report = fit(&model, target, params, options, progress)?;
    let scene = model.scene_at(&report.x_si)?;
    let (prediction_mm, _) = model.predict(&report.x_si)?;
    let value = |key: &str| report.param(key).map_or(0.0, |p| p.value);
    Ok(Fitted {
        stop_offset_s: value(STOP_OFFSET_KEY),
        baseline_m: value(BASELINE_KEY),
        scene,
        prediction_mm,
        report,
    })
}

/// A scene's gap on a held-out recording: its physical values fixed, the
/// nuisances refitted (that recording's own clock and Δx offset).
pub fn held_out_fit(
    scene: &Scene,
    fast: &Arc<FastModel>,
    target: &Target,
    exposure_s: f64,
    progress: &Progress,
) -> Result<Fitted, DiagnosisError> {
    let options = FitOptions {
        profile: false,
        ..FitOptions::default()
    };
    fit_hypothesis(
        scene,
        fast,
        &nuisances(),
        target,
        exposure_s,
        &options,
        progress,
    )
}

/// The windowed trace target of a recording.
pub fn trace_target(
    recorded: &RecordedTarget,
    window_s: Option<(f64, f64)>,
) -> Result<Target, DiagnosisError> {
    let mut t = Target::trace(
        &recorded.times_from_stop_s,
        &recorded.dx_mm,
        &recorded.sigma_mm,
    )?;
    if let Some((a, b)) = window_s {
        t = t.window(a, b)?;
    }
    Ok(t)
}

/// A parameter's value and 95 % interval in SI.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamValue {
    pub value: f64,
    pub ci95: [f64; 2],
    pub unit: &'static str,
}

/// The physical parameters of a report (nuisances apart).
pub fn param_values(report: &FitReport, keys: &[String]) -> BTreeMap<String, ParamValue> {
    keys.iter()
        .filter_map(|k| {
            report.params.get(k).map(|p| {
                let ci = if p.ci95.iter().all(|v| v.is_finite()) {
                    p.ci95
                } else {
                    p.ci95_wald
                };
                (
                    k.clone(),
                    ParamValue {
                        value: p.value,
                        ci95: ci,
                        unit: p.unit,
                    },
                )
            })
        })
        .collect()
}

/// `base` with `term`'s switch applied (a term without parameters).
pub fn with_switch(base: &Scene, term: &EffectTerm) -> Scene {
    let mut s = base.clone();
    if let Some(on) = term.switch {
        on(&mut s);
    }
    s
}

/// `scene` with the physical values of `x` (keys in `order`) written in.
pub fn scene_with(scene: &Scene, order: &[String], x: &[f64]) -> Result<Scene, DiagnosisError> {
    let mut s = scene.clone();
    for (k, &v) in order.iter().zip(x) {
        if k == STOP_OFFSET_KEY || k == BASELINE_KEY {
            continue;
        }
        s = set_si(&s, k, v).map_err(|e| DiagnosisError::Term {
            name: k.clone(),
            reason: e.to_string(),
        })?;
    }
    Ok(s)
}
