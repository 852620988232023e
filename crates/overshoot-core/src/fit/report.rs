//! The fit report: everything lmfit's `fit_report` and PEST's `.rec`/identifiability
//! outputs give, as one serde value (the CLI writes it as `fit.json`).
//!
//! Formulas: see `fit/stats.rs` (χ²_red, R², AIC, BIC, covariance,
//! identifiability) and `fit/profile.rs` (profile intervals). The
//! Wald interval is `x̂ ± q·se` with `q = t_{ν,0.975}` when the covariance is
//! scaled by χ²_red, `q = z_{0.975} = 1.96` when σ is taken as known; for a
//! parameter on a log scale it is taken on `ln x̂` (`x̂·e^{±q·se/x̂}`, never
//! negative); it is not clipped to the box (the profile interval is). All values are SI, in
//! the unit named by `unit`.

use super::global::LocalMinimum;
use super::lm::StopReason;
use super::param::Scale;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;

/// One parameter's result (SI).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamReport {
    pub value: f64,
    /// Standard error from the covariance (NaN if it could not be formed).
    pub stderr: f64,
    /// 95 % profile-likelihood interval (NaN if its profile failed).
    pub ci95: [f64; 2],
    /// True for an end of `ci95` that is the box bound, not a crossing.
    pub ci95_hits_bound: [bool; 2],
    /// 95 % Wald interval `value ± q·stderr` (on `ln value` for a log-scale
    /// parameter: `value·e^{±q·stderr/value}`).
    pub ci95_wald: [f64; 2],
    /// SI unit ("Pa", "s", "Pa*s", "rad", "m", "1").
    pub unit: &'static str,
    /// PEST identifiability ι ∈ [0, 1].
    pub identifiability: f64,
    /// Variance factor for correlated residuals (`fit::hac`, ≥ 1; 1 when
    /// off or not applicable): `stderr`, `ci95_wald` and the profile
    /// threshold include it.
    pub interval_inflation: f64,
    pub bounds: [f64; 2],
    pub start: f64,
    pub scale: Scale,
    pub nuisance: bool,
    /// The profile visited: `[value, Δχ²]`, sorted by value.
    pub profile: Vec<[f64; 2]>,
}

/// Something the user should know about the result.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FitWarning {
    Correlated {
        a: String,
        b: String,
        rho: f64,
    },
    NotIdentifiable {
        key: String,
        identifiability: f64,
    },
    RankDeficient {
        rank: usize,
        n_params: usize,
    },
    AtBound {
        key: String,
        upper: bool,
    },
    ProfileHitsBound {
        key: String,
        upper: bool,
    },
    ProfileFailed {
        key: String,
        reason: String,
    },
    ProfileNotConverged {
        key: String,
    },
    BetterMinimumOnProfile {
        key: String,
        chi2: f64,
        chi2_fit: f64,
    },
    NotConverged {
        stop: StopReason,
    },
    ChiSquareRedOutside {
        chi2_red: f64,
        lo: f64,
        hi: f64,
    },
    NoDegreesOfFreedom,
    /// The residuals are correlated in time; the intervals were widened.
    CorrelatedResiduals {
        lag1: f64,
        largest_inflation: f64,
    },
}

impl fmt::Display for FitWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitWarning::Correlated { a, b, rho } => {
                write!(f, "parameters {a} and {b} correlated ρ={rho:.3}")
            }
            FitWarning::CorrelatedResiduals {
                lag1,
                largest_inflation,
            } => write!(
                f,
                "residuals correlated in time (lag-1 ρ = {lag1:.2}): intervals widened by up to {:.2}× for it (HAC)",
                largest_inflation.sqrt()
            ),
            FitWarning::NotIdentifiable {
                key,
                identifiability,
            } => {
                write!(f, "{key} not identifiable ({identifiability:.2})")
            }
            FitWarning::RankDeficient { rank, n_params } => write!(
                f,
                "weighted Jacobian has rank {rank} < {n_params}: standard errors cover the identifiable directions only; trust the profile intervals"
            ),
            FitWarning::AtBound { key, upper } => {
                write!(
                    f,
                    "{key} at its {} bound",
                    if *upper { "upper" } else { "lower" }
                )
            }
            FitWarning::ProfileHitsBound { key, upper } => write!(
                f,
                "95 % interval of {key} hits the {} bound of the box",
                if *upper { "upper" } else { "lower" }
            ),
            FitWarning::ProfileFailed { key, reason } => {
                write!(f, "profile of {key} failed: {reason}")
            }
            FitWarning::ProfileNotConverged { key } => {
                write!(
                    f,
                    "profile of {key}: some re-optimisations did not converge"
                )
            }
            FitWarning::BetterMinimumOnProfile {
                key,
                chi2,
                chi2_fit,
            } => write!(
                f,
                "profile of {key} met χ² = {chi2:.6e} below the fit's {chi2_fit:.6e}: the fit missed the minimum (try the global stage)"
            ),
            FitWarning::NotConverged { stop } => {
                write!(f, "optimiser stopped without converging: {stop:?}")
            }
            FitWarning::ChiSquareRedOutside { chi2_red, lo, hi } => write!(
                f,
                "χ²_red = {chi2_red:.3} outside {lo:.3}..{hi:.3}: the model misses the data or σ is mis-stated"
            ),
            FitWarning::NoDegreesOfFreedom => {
                write!(
                    f,
                    "as many parameters as data: χ²_red undefined, covariance not scaled"
                )
            }
        }
    }
}

/// The whole result of a fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitReport {
    /// Fitted physical parameters by key.
    pub params: BTreeMap<String, ParamReport>,
    /// Nuisance parameters by key (same fields).
    pub nuisance: BTreeMap<String, ParamReport>,
    /// Parameter keys in input order: the order of `covariance`, `correlation` and `x_si`.
    pub order: Vec<String>,
    /// Optimum, SI, in `order`.
    pub x_si: Vec<f64>,
    pub chi2: f64,
    pub chi2_red: f64,
    pub r2: f64,
    pub aic: f64,
    pub bic: f64,
    pub n_data: usize,
    /// Samples of the target excluded as NaN.
    pub n_excluded: usize,
    pub n_params: usize,
    pub dof: usize,
    /// Covariance in SI (`order` × `order`).
    pub covariance: Vec<Vec<f64>>,
    pub correlation: Vec<Vec<f64>>,
    /// True: covariance and thresholds scaled by `s² = χ²_red` (lmfit's `scale_covar`).
    pub covariance_scaled: bool,
    /// Δχ² that bounds the 95 % profile interval.
    pub profile_delta_chi2: f64,
    /// Singular values of the unit-box weighted Jacobian and how many were kept.
    pub singular_values: Vec<f64>,
    pub rank: usize,
    /// Model evaluations in all (global stage, LM, Jacobian, profiles).
    pub evaluations: usize,
    /// Evaluations until the optimum (before the report's Jacobian and profiles).
    pub evaluations_fit: usize,
    /// The Huber threshold on the weighted residuals when the loss was
    /// robust (`fit::robust`; `chi2` is then Σ ρ(r), `residuals` the
    /// transformed ones); `None` = least squares.
    pub huber_threshold: Option<f64>,
    pub wall_s: f64,
    pub stop_reason: StopReason,
    pub iterations: usize,
    /// Distinct minima of the global stage (empty without it), best first.
    pub global_minima: Vec<LocalMinimum>,
    /// Weighted residuals `(model − data)/σ` at the optimum.
    pub residuals: Vec<f64>,
    pub warnings: Vec<FitWarning>,
}

impl FitReport {
    /// A parameter by key, physical or nuisance.
    pub fn param(&self, key: &str) -> Option<&ParamReport> {
        self.params.get(key).or_else(|| self.nuisance.get(key))
    }

    /// Warnings as text, one per line.
    pub fn warning_messages(&self) -> Vec<String> {
        self.warnings.iter().map(|w| w.to_string()).collect()
    }
}
