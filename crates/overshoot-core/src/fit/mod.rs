//! # fit — a generic weighted least-squares fit engine
//!
//! `fit` fits any model given as a [`FitModel`] (a map from a parameter
//! vector in SI to predictions at a target's samples) to a [`Target`]
//! (values with σ per sample: a trace in a time window, named features, or
//! both concatenated), over parameters named by dotted scene keys with boxes
//! and units ([`ParamSpec`], parsed from `zonules.youngs_modulus=10kPa..2MPa`).
//! It knows nothing about scenes or FSI: the caller checks the keys against
//! the scene, builds a model that writes the parameters into it, and maps the
//! [`FitReport`] back. The pipeline is
//!
//! ```text
//! ParamSpec[] ─► unit box z∈[0,1]ⁿ (log or linear per parameter)
//!   ─► global::multi_start (Halton design, LM from the best seeds)   [optional]
//!   ─► lm::levenberg_marquardt (bounded, projected, FD Jacobian in z)
//!   ─► stats (SVD of J_z: covariance, correlation, PEST identifiability)
//!   ─► profile (profile-likelihood 95 % intervals, re-optimising the others)
//!   ─► FitReport (serde; `fit.json`)
//! ```
//!
//! The objective is `χ²(x) = Σ_i ((m_i(x) − y_i)/σ_i)²`. Parameters with a
//! positive box move on `ln x`, others on `x`, both mapped affinely onto
//! `[0, 1]`; bounds are enforced by projection, so nothing distorts the
//! covariance near a bound. Standard errors come from `s²·(J_xᵀ J_x)⁻¹` with
//! `s² = χ²_red` (lmfit's `scale_covar=True`, switchable); the 95 % intervals
//! from the profile likelihood at `Δχ² = t²_{ν,0.975}·s²` (→ 3.84·s² for many
//! data), besides the Wald interval. Every model call polls the caller's
//! [`Progress`](crate::progress::Progress) for cancellation and counts
//! against an evaluation budget; a model failure or NaN at a trial point is a
//! rejected step, at the start a [`FitError`] with the point. Determinism: no
//! randomness except the seeded design shift; the same inputs give the same
//! report bit for bit (apart from `wall_s`).
//!
//! Files: [`param`] (specs, units, transform), [`model`] (trait),
//! [`target`] (weighted data, residuals), [`trace_csv`] (the recorded
//! target from `trace.csv`), `objective` (residuals in z,
//! Jacobian), [`lm`], [`global`], `profile`, `stats`, [`quantile`] (χ²
//! and t quantiles), [`report`], [`run`] (the driver [`fit()`]); for
//! scenes [`scene_model`] (a scene as a model), [`scene_fit`] (the fit of a
//! recorded trace with its closing full FE check) and [`space_mapping`]
//! (the fast model corrected by the full model's motion).
//!
//! ```
//! use overshoot_core::fit::{fit, ClosureModel, FitOptions, ParamSpec, Target};
//! use overshoot_core::progress::Progress;
//! let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.01).collect();
//! let y: Vec<f64> = t.iter().map(|t| 2.0 * (-3.0 * t).exp()).collect();
//! let target = Target::trace(&t, &y, &vec![0.01; t.len()]).unwrap();
//! let params = [ParamSpec::parse("amp=0.1..10").unwrap(), ParamSpec::parse("rate=0.1..100").unwrap()];
//! let model = ClosureModel::new(t.len(), |x, out| {
//!     out.iter_mut().zip(&t).for_each(|(o, t)| *o = x[0] * (-x[1] * t).exp());
//!     Ok(())
//! });
//! let report = fit(&model, &target, &params, &FitOptions::default(), &Progress::none()).unwrap();
//! assert!((report.params["rate"].value - 3.0).abs() < 1e-6);
//! ```

pub mod feature_fit;
pub mod feature_target;
pub mod global;
pub(crate) mod hac;
pub mod lm;
pub mod model;
pub(crate) mod objective;
pub mod outputs;
pub mod param;
pub(crate) mod profile;
pub mod quantile;
pub mod recorded_video;
pub mod report;
pub mod robust;
pub mod run;
pub mod scene_fit;
pub mod scene_model;
pub mod space_mapping;
pub(crate) mod stats;
pub mod target;
pub mod trace_csv;

#[cfg(test)]
mod tests;

pub use global::{GlobalOptions, LocalMinimum};
pub use lm::{LmOptions, StopReason};
pub use model::{AdditiveOffset, ClosureModel, FitModel, FitModelError};
pub use objective::Difference;
pub use param::{ParamSpec, ParamSpecError, ParamSpecProblem, Scale, UnitDimension};
pub use report::{FitReport, FitWarning, ParamReport};
pub use run::{FitError, FitOptions, fit};
pub use target::{Target, TargetError};
