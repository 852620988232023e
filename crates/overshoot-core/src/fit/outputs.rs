//! The text outputs of a scene fit, one writer for every front end (the
//! CLI's `fit --out DIR` and the app's Export): `fit.json` (parameters
//! with intervals and identifiability, nuisances, χ², AIC/BIC, R²,
//! correlations, the model used and its checks, warnings; values SI) and
//! `residuals.csv` (per sample: τ, data, σ, fitted, weighted residual;
//! per feature for a features fit).

use serde_json::{Map, Value, json};

use super::feature_fit::FeatureFitResult;
use super::report::{FitReport, ParamReport};
use super::scene_fit::SceneFitResult;

fn entry(p: &ParamReport) -> Value {
    json!({
        "value": p.value,
        "stderr": p.stderr,
        "ci95": p.ci95,
        "ci95_hits_bound": p.ci95_hits_bound,
        "ci95_wald": p.ci95_wald,
        "unit": p.unit,
        "identifiability": p.identifiability,
        "interval_inflation": p.interval_inflation,
        "bounds": p.bounds,
    })
}

/// The keys of `fit.json` every fit has: parameters, nuisances, the
/// statistics and the engine's figures.
fn report_json(r: &FitReport) -> Map<String, Value> {
    let params: Map<String, Value> = r
        .params
        .iter()
        .map(|(k, p)| (k.clone(), entry(p)))
        .collect();
    let nuisance: Map<String, Value> = r
        .nuisance
        .iter()
        .map(|(k, p)| (k.clone(), entry(p)))
        .collect();
    let v = json!({
        "params": params,
        "nuisance": nuisance,
        "order": r.order,
        "chi2": r.chi2,
        "chi2_red": r.chi2_red,
        "aic": r.aic,
        "bic": r.bic,
        "r2": r.r2,
        "n_data": r.n_data,
        "dof": r.dof,
        "correlation": r.correlation,
        "evaluations": r.evaluations,
        "evaluations_fit": r.evaluations_fit,
        "huber_threshold": r.huber_threshold,
        "global_minima": r.global_minima,
        "fit_wall_s": r.wall_s,
        "warnings": r.warning_messages(),
        "stop_reason": format!("{:?}", r.stop_reason),
    });
    match v {
        Value::Object(m) => m,
        _ => unreachable!("a JSON object"),
    }
}

/// The `fit.json` of `result`.
/// What [`fit_files`] could not make.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    Plot(#[from] crate::plot_png::PlotError),
    #[error("fit.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// The files of a trace fit, by name, `fit.json` last: `residuals.csv`,
/// `fitted_scene.toml`, `fit.png` (data, fit and weighted residuals) and
/// `fit.json` — one set for `overshoot-cli fit --out DIR` and the app's
/// Export, written by the caller in one atomic set
/// ([`crate::atomic_io::write_all_atomic`]).
pub fn fit_files(result: &SceneFitResult) -> Result<Vec<(&'static str, Vec<u8>)>, OutputError> {
    Ok(vec![
        ("residuals.csv", residuals_csv(result).into_bytes()),
        (
            "fitted_scene.toml",
            result.fitted_scene.to_toml().into_bytes(),
        ),
        (
            "fit.png",
            crate::plot_png::traces_png(
                &result.times_from_stop_s,
                &result.data_mm,
                &result.sigma_mm,
                &[(&result.fitted_mm, [30, 90, 220])],
            )?,
        ),
        (
            "fit.json",
            serde_json::to_string_pretty(&fit_json(result))?.into_bytes(),
        ),
    ])
}

/// The files of a features fit (no trace to plot): `residuals.csv`,
/// `fitted_scene.toml` and `fit.json`.
pub fn feature_fit_files(
    result: &FeatureFitResult,
) -> Result<Vec<(&'static str, Vec<u8>)>, OutputError> {
    Ok(vec![
        ("residuals.csv", feature_residuals_csv(result).into_bytes()),
        (
            "fitted_scene.toml",
            result.fitted_scene.to_toml().into_bytes(),
        ),
        (
            "fit.json",
            serde_json::to_string_pretty(&feature_fit_json(result))?.into_bytes(),
        ),
    ])
}

pub fn fit_json(result: &SceneFitResult) -> Value {
    let mut m = report_json(&result.report);
    let extra = json!({
        "evaluation_times": result.evaluation_times,
        "wall_s": result.wall_s,
        "model": result.model,
        "full_model_reason": result.full_model_reason,
        "fast_build": result.fast_build,
        "full_model_check": result.full_model_check,
        // the fast model's own fit when the closing check replaced it
        "fast_model_fit": result.fast_report.as_ref().map(|r| Value::Object(report_json(r))),
    });
    if let Value::Object(e) = extra {
        m.extend(e);
    }
    Value::Object(m)
}

/// The `fit.json` of a features fit: as [`fit_json`], with the feature
/// table (target, before, fitted, error %, the full model's value), the
/// largest lens tilt and the target's source and sign convention.
pub fn feature_fit_json(result: &FeatureFitResult) -> Value {
    let mut m = report_json(&result.report);
    let extra = json!({
        "target": "features",
        "features": result.features,
        "max_tilt_deg": result.max_tilt_deg,
        "source": result.source,
        "sign_convention": result.sign_convention,
        "evaluation_times": result.evaluation_times,
        "wall_s": result.wall_s,
        "model": result.model,
        "full_model_reason": result.full_model_reason,
        "fast_build": result.fast_build,
        "full_model_check": result.full_model_check,
    });
    if let Value::Object(e) = extra {
        m.extend(e);
    }
    Value::Object(m)
}

/// The `residuals.csv` of a features fit: one row per feature.
pub fn feature_residuals_csv(result: &FeatureFitResult) -> String {
    let mut s = String::from("feature,unit,target,sigma,before,fitted,error_pct,residual_sigma\n");
    for f in &result.features {
        s += &format!(
            "{},{},{},{},{},{},{},{}\n",
            f.name,
            f.unit,
            f.target,
            f.sigma,
            f.before,
            f.fitted,
            f.error_pct,
            (f.fitted - f.target) / f.sigma
        );
    }
    s
}

/// The `residuals.csv` of `result`.
pub fn residuals_csv(result: &SceneFitResult) -> String {
    let mut s = String::from("t_from_stop_s,data_mm,sigma_mm,fitted_mm,residual_sigma\n");
    for i in 0..result.times_from_stop_s.len() {
        let (d, sg, f) = (result.data_mm[i], result.sigma_mm[i], result.fitted_mm[i]);
        s += &format!(
            "{},{d},{sg},{f},{}\n",
            result.times_from_stop_s[i],
            (f - d) / sg
        );
    }
    s
}
