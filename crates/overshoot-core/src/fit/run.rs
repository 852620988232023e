//! The fit driver: optional global stage → Levenberg–Marquardt → Jacobian at
//! the optimum → covariance, identifiability, profiles → [`FitReport`].

use super::global::{GlobalOptions, LocalMinimum, multi_start};
use super::hac::hac_inflation;
use super::lm::{LmError, LmOptions, levenberg_marquardt};
use super::model::FitModel;
use super::objective::{EvalError, Objective};
use super::param::{ParamSpec, Scale};
use super::profile::profile_parameter;
use super::quantile::{chi2_quantile, student_t_quantile};
use super::report::{FitReport, FitWarning, ParamReport};
use super::robust::{HUBER_K, robust_scale};
use super::stats::{correlation, information_criteria, jacobian_stats};
use super::target::Target;
use crate::progress::Progress;
use nalgebra::DMatrix;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// Fit settings; every field states its default.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitOptions {
    pub lm: LmOptions,
    /// Multi-start stage before LM (default on, see [`GlobalOptions`]).
    pub global: Option<GlobalOptions>,
    /// Profile-likelihood intervals (default true; false leaves `ci95` NaN).
    pub profile: bool,
    /// Scale the covariance and the profile threshold by χ²_red (default true, as lmfit).
    pub scale_covariance: bool,
    /// Huber loss on a trace target (`fit::robust`; default false, i.e.
    /// least squares as lmfit; [`FitOptions::for_recording`] turns it on).
    pub robust: bool,
    /// Widen the intervals of a trace target for residuals correlated in
    /// time (`fit::hac`: sandwich covariance, Andrews bandwidth; default true).
    pub correlated_residuals: bool,
    /// Evaluation budget of global stage + LM (default 20 000).
    pub max_evaluations: usize,
    /// Evaluation budget of each parameter's profile (default 4 000).
    pub profile_max_evaluations: usize,
    /// Relative singular-value cut-off for covariance and identifiability (default 1e-3).
    pub svd_relative_threshold: f64,
    /// Warn when |ρ| exceeds this (default 0.95).
    pub correlation_warning: f64,
    /// Warn when identifiability is below this (default 0.9).
    pub identifiability_warning: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            lm: LmOptions::default(),
            global: Some(GlobalOptions::default()),
            profile: true,
            scale_covariance: true,
            robust: false,
            correlated_residuals: true,
            max_evaluations: 20_000,
            profile_max_evaluations: 4_000,
            svd_relative_threshold: 1e-3,
            correlation_warning: 0.95,
            identifiability_warning: 0.9,
        }
    }
}

impl FitOptions {
    /// The settings for a recorded video trace: the defaults with the
    /// Huber loss (`fit::robust`), as `overshoot-cli fit` uses them.
    pub fn for_recording() -> Self {
        Self {
            robust: true,
            ..Self::default()
        }
    }
}

/// Why a fit could not be done.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("no parameters to fit")]
    NoParameters,
    #[error("parameter `{key}` is given twice")]
    DuplicateKey { key: String },
    #[error("the model predicts {n_outputs} values but the target has {n_data} samples")]
    SizeMismatch { n_outputs: usize, n_data: usize },
    #[error("{n_data} data for {n_params} parameters")]
    TooFewData { n_data: usize, n_params: usize },
    #[error("the model failed at the start {x_si:?}: {source}")]
    StartFailed {
        x_si: Vec<f64>,
        source: super::model::FitModelError,
    },
    #[error("the model predicts {value} for output {output} at {x_si:?}")]
    NonFiniteOutput {
        output: usize,
        value: f64,
        x_si: Vec<f64>,
    },
    #[error("the finite-difference Jacobian failed near {x_si:?}: {reason}")]
    Jacobian { x_si: Vec<f64>, reason: String },
    #[error("evaluation budget of {max_evaluations} spent before the first evaluation")]
    NoBudget { max_evaluations: usize },
    #[error("cancelled by the user")]
    Cancelled,
}

fn describe(e: &EvalError) -> String {
    match e {
        EvalError::Model(m) => m.to_string(),
        EvalError::NonFinite { output, value } => format!("output {output} is {value}"),
        EvalError::Cancelled => "cancelled".into(),
        EvalError::Budget => "evaluation budget spent".into(),
    }
}

fn lm_error(e: LmError, obj: &Objective, z: &[f64], max_evaluations: usize) -> FitError {
    let x_si = obj.x_of(z);
    match e {
        LmError::Cancelled => FitError::Cancelled,
        LmError::Start(EvalError::Model(source)) => FitError::StartFailed { x_si, source },
        LmError::Start(EvalError::NonFinite { output, value }) => FitError::NonFiniteOutput {
            output,
            value,
            x_si,
        },
        LmError::Start(EvalError::Budget) => FitError::NoBudget { max_evaluations },
        LmError::Start(EvalError::Cancelled) => FitError::Cancelled,
        LmError::Jacobian(e) => FitError::Jacobian {
            x_si,
            reason: describe(&e),
        },
    }
}

/// Fit `model` to `target` over `params` (see the module doc of [`super`]).
pub fn fit(
    model: &dyn FitModel,
    target: &Target,
    params: &[ParamSpec],
    options: &FitOptions,
    progress: &Progress,
) -> Result<FitReport, FitError> {
    let clock = Instant::now();
    let n = params.len();
    if n == 0 {
        return Err(FitError::NoParameters);
    }
    for (i, p) in params.iter().enumerate() {
        if params[..i].iter().any(|q| q.key == p.key) {
            return Err(FitError::DuplicateKey { key: p.key.clone() });
        }
    }
    if model.n_outputs() != target.len() {
        return Err(FitError::SizeMismatch {
            n_outputs: model.n_outputs(),
            n_data: target.len(),
        });
    }
    let n_data = target.len();
    if n_data < n {
        return Err(FitError::TooFewData {
            n_data,
            n_params: n,
        });
    }
    let obj = Objective::new(model, target, params, progress, options.max_evaluations);
    let z_start: Vec<f64> = params.iter().map(|p| p.to_unit(p.start_si)).collect();
    let err = |e| lm_error(e, &obj, &z_start, options.max_evaluations);

    // 1. Optimum.
    progress.report(0.0, "fit: optimise");
    let (best, minima) = match &options.global {
        Some(g) => multi_start(&obj, &z_start, g, &options.lm).map_err(err)?,
        None => {
            let all: Vec<usize> = (0..n).collect();
            let r = levenberg_marquardt(&obj, &z_start, &all, &options.lm).map_err(err)?;
            (r.clone(), vec![r])
        }
    };
    // 1b. Robust loss (trace targets): Huber at k × the least-squares
    // optimum's robust residual scale, LM again from that optimum.
    let mut best = best;
    let mut huber_threshold = None;
    if options.robust
        && target.times_s().is_some()
        && let Some(scale) = robust_scale(&best.residuals)
    {
        let k = HUBER_K * scale;
        obj.huber_threshold.set(Some(k));
        let all: Vec<usize> = (0..n).collect();
        best = levenberg_marquardt(&obj, &best.z, &all, &options.lm).map_err(err)?;
        huber_threshold = Some(k);
    }
    let evaluations_fit = obj.evaluations.get();
    let z_hat = best.z.clone();
    let x_hat = obj.x_of(&z_hat);
    let chi2 = best.chi2;
    let mut warnings = Vec::new();
    if !best.stop.converged() {
        warnings.push(FitWarning::NotConverged { stop: best.stop });
    }

    // 2. Jacobian and covariance at the optimum (its own budget).
    obj.extend_budget(2 * n + 1);
    let all: Vec<usize> = (0..n).collect();
    let jac_z = obj
        .jacobian(
            &z_hat,
            &best.residuals,
            &all,
            options.lm.difference,
            options.lm.step_z,
        )
        .map_err(|e| match e {
            EvalError::Cancelled => FitError::Cancelled,
            e => FitError::Jacobian {
                x_si: x_hat.clone(),
                reason: describe(&e),
            },
        })?;
    let dof = n_data - n;
    let scaled = options.scale_covariance && dof > 0;
    if dof == 0 {
        warnings.push(FitWarning::NoDegreesOfFreedom);
    }
    let chi2_red = if dof > 0 { chi2 / dof as f64 } else { f64::NAN };
    let s2 = if scaled { chi2_red } else { 1.0 };
    let st = jacobian_stats(&jac_z, s2, options.svd_relative_threshold);
    if st.rank < n {
        warnings.push(FitWarning::RankDeficient {
            rank: st.rank,
            n_params: n,
        });
    }
    // 2b. Correlated residuals (trace targets): variance factors ≥ 1.
    let inflation = match target.times_s() {
        Some(t) if options.correlated_residuals && dof > 0 => hac_inflation(
            &jac_z,
            &best.residuals,
            t,
            &(&st.covariance_z * (chi2_red / s2)),
            chi2_red,
        ),
        _ => None,
    };
    let factor: Vec<f64> = inflation
        .as_ref()
        .map_or_else(|| vec![1.0; n], |i| i.factor.clone());
    if let Some(i) = &inflation {
        let largest = i.factor.iter().copied().fold(1.0, f64::max);
        if largest > 1.5 {
            warnings.push(FitWarning::CorrelatedResiduals {
                lag1: i.lag1,
                largest_inflation: largest,
            });
        }
    }
    // the naive covariance with each variance scaled by its factor
    // (correlations unchanged)
    let covariance_z = DMatrix::from_fn(n, n, |i, j| {
        st.covariance_z[(i, j)] * (factor[i] * factor[j]).sqrt()
    });
    let dxdz: Vec<f64> = params
        .iter()
        .zip(&x_hat)
        .map(|(p, &x)| p.dx_dz(x))
        .collect();
    let cov_x = DMatrix::from_fn(n, n, |i, j| dxdz[i] * covariance_z[(i, j)] * dxdz[j]);
    let corr = correlation(&covariance_z);
    // q: two-sided 95 % critical value; profile threshold c = q² s².
    let q = if scaled {
        student_t_quantile(0.975, dof as f64)
    } else {
        chi2_quantile(0.95, 1.0).sqrt()
    };
    let c = q * q * s2;

    // 3. Profiles.
    let mut reports = Vec::with_capacity(n);
    for (k, p) in params.iter().enumerate() {
        let se_x = cov_x[(k, k)].sqrt();
        let se_z = covariance_z[(k, k)].sqrt();
        let c_k = c * factor[k];
        let mut ci95 = [f64::NAN; 2];
        let mut hits = [false; 2];
        let mut points = Vec::new();
        if options.profile {
            progress.report(k as f64 / n as f64, &format!("fit: profile {}", p.key));
            obj.extend_budget(options.profile_max_evaluations);
            let slopes: Vec<f64> = (0..n)
                .map(|j| {
                    let s = covariance_z[(j, k)] / covariance_z[(k, k)];
                    if j == k || !s.is_finite() { 0.0 } else { s }
                })
                .collect();
            match profile_parameter(&obj, &z_hat, chi2, k, c_k, q * se_z, &slopes, &options.lm) {
                Ok(pr) => {
                    ci95 = [p.from_unit(pr.lo.z), p.from_unit(pr.hi.z)];
                    hits = [pr.lo.hits_bound, pr.hi.hits_bound];
                    points = pr
                        .points
                        .iter()
                        .map(|&(z, d)| [p.from_unit(z), d])
                        .collect();
                    for (upper, hit) in [(false, hits[0]), (true, hits[1])] {
                        if hit {
                            warnings.push(FitWarning::ProfileHitsBound {
                                key: p.key.clone(),
                                upper,
                            });
                        }
                    }
                    if pr.unconverged {
                        warnings.push(FitWarning::ProfileNotConverged { key: p.key.clone() });
                    }
                    if let Some((chi2_better, _)) = pr.better {
                        warnings.push(FitWarning::BetterMinimumOnProfile {
                            key: p.key.clone(),
                            chi2: chi2_better,
                            chi2_fit: chi2,
                        });
                    }
                }
                Err(LmError::Cancelled) => return Err(FitError::Cancelled),
                Err(LmError::Start(e) | LmError::Jacobian(e)) => {
                    warnings.push(FitWarning::ProfileFailed {
                        key: p.key.clone(),
                        reason: describe(&e),
                    });
                }
            }
        }
        if z_hat[k] <= 0.0 || z_hat[k] >= 1.0 {
            warnings.push(FitWarning::AtBound {
                key: p.key.clone(),
                upper: z_hat[k] >= 1.0,
            });
        }
        if st.identifiability[k] < options.identifiability_warning {
            warnings.push(FitWarning::NotIdentifiable {
                key: p.key.clone(),
                identifiability: st.identifiability[k],
            });
        }
        reports.push(ParamReport {
            value: x_hat[k],
            stderr: se_x,
            ci95,
            ci95_hits_bound: hits,
            ci95_wald: wald_interval(x_hat[k], se_x, q, p.scale),
            unit: p.si_unit(),
            identifiability: st.identifiability[k],
            interval_inflation: factor[k],
            bounds: [p.lo_si, p.hi_si],
            start: p.start_si,
            scale: p.scale,
            nuisance: p.nuisance,
            profile: points,
        });
    }
    for i in 0..n {
        for j in i + 1..n {
            if corr[i][j].abs() > options.correlation_warning {
                warnings.push(FitWarning::Correlated {
                    a: params[i].key.clone(),
                    b: params[j].key.clone(),
                    rho: corr[i][j],
                });
            }
        }
    }
    if dof > 0 {
        // χ²_red of a correct model with correct σ lies within 1 ± 4√(2/ν) (≈ 4 standard deviations).
        let spread = 4.0 * (2.0 / dof as f64).sqrt();
        let (lo, hi) = ((1.0 - spread).max(0.0), 1.0 + spread);
        if !(lo..=hi).contains(&chi2_red) {
            warnings.push(FitWarning::ChiSquareRedOutside { chi2_red, lo, hi });
        }
    }

    let (aic, bic) = information_criteria(chi2, n_data, n);
    let mut minima: Vec<LocalMinimum> = minima
        .iter()
        .map(|m| LocalMinimum {
            chi2: m.chi2,
            x_si: obj.x_of(&m.z),
        })
        .collect();
    minima.sort_by(|a, b| a.chi2.total_cmp(&b.chi2));
    minima.dedup_by(|a, b| (a.chi2 - b.chi2).abs() <= 1e-9 * b.chi2.abs().max(1e-300));
    let mut physical = BTreeMap::new();
    let mut nuisance = BTreeMap::new();
    for (p, r) in params.iter().zip(reports) {
        let map = if p.nuisance {
            &mut nuisance
        } else {
            &mut physical
        };
        map.insert(p.key.clone(), r);
    }
    progress.report(1.0, "fit: done");
    Ok(FitReport {
        params: physical,
        nuisance,
        order: params.iter().map(|p| p.key.clone()).collect(),
        x_si: x_hat,
        chi2,
        chi2_red,
        r2: 1.0 - chi2 / target.weighted_total_ss(),
        aic,
        bic,
        n_data,
        n_excluded: target.n_excluded(),
        n_params: n,
        dof,
        covariance: (0..n)
            .map(|i| (0..n).map(|j| cov_x[(i, j)]).collect())
            .collect(),
        correlation: corr,
        covariance_scaled: scaled,
        profile_delta_chi2: c,
        singular_values: st.singular_values,
        rank: st.rank,
        evaluations: obj.evaluations.get(),
        evaluations_fit,
        huber_threshold,
        wall_s: clock.elapsed().as_secs_f64(),
        stop_reason: best.stop,
        iterations: best.iterations,
        global_minima: if options.global.is_some() {
            minima
        } else {
            Vec::new()
        },
        residuals: best.residuals,
        warnings,
    })
}

/// The 95 % Wald interval of `x` with standard error `se` and quantile
/// `q`: `x ± q·se` on a linear scale; on a log scale the same on `ln x`
/// (`se/x` its standard error by the delta method), `x·e^{±q·se/x}`, so
/// a positive parameter never gets a negative end.
fn wald_interval(x: f64, se: f64, q: f64, scale: Scale) -> [f64; 2] {
    match scale {
        Scale::Log if x > 0.0 => {
            let w = q * se / x;
            [x * (-w).exp(), x * w.exp()]
        }
        _ => [x - q * se, x + q * se],
    }
}
