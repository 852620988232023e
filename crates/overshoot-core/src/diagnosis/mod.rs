//! # diagnosis — where the model and a recording part, which unmodelled
//! effect explains it, and how much of the gap it closes
//!
//! ```text
//! recording ─► baseline fit (fast model; by default E_z and C_min free,
//!              plus the stop offset and Δx baseline nuisances)
//!   ─► the fast model corrected by one full FE run at the baseline's
//!      optimum (output space mapping, fit::space_mapping), the baseline
//!      refitted on it; every fast-model hypothesis below uses it
//!   ─► noise scale from the data (noise::noise_scale)
//!   ─► where: the residual by phase and channel, χ² and a significance
//!      test (phases); by feature, against a bootstrap σ (features)
//!   ─► which: every registry term (model::effects) refitted with the
//!      baseline's parameters (in parallel), ranked by ΔBIC; when no
//!      single term explains the data, the best term paired with each
//!      other one that gains; Ljung–Box whiteness before/after
//!   ─► verdict: a term | a pair | "none" | "unexplained"
//!   ─► how much: the gap before/after on the fitted recording and on
//!      held-out recordings (physical values fixed, nuisances refitted)
//! ```
//!
//! **Noise.** The detector's per-frame σ is a model of the noise, not a
//! measurement of it: χ² of a correct model is only ≈ n if that σ is
//! right. Every χ² here is in units of the *measured* noise, `σ·s` with
//! `s` read from the second differences of the baseline's normalised
//! residual (robust, blind to smooth misfit; `noise`). A hypothesis is
//! *consistent with noise* when on each channel `χ² ≤ ν + 3√(2ν)` (ν that
//! channel's samples less its share of the parameters) and its residual
//! passes Ljung–Box at p ≥ 0.001 (halved per channel), or when the
//! systematic part of what is left is within the chain's systematic floor
//! (`run::DX_SYSTEMATIC_FLOOR_UM`, `hypothesis::P1_SYSTEMATIC_FLOOR_UM`):
//! the detector's position-dependent error is smooth in time and fails a
//! whiteness test without being a missing effect.
//!
//! **Decision.** `BIC = χ² + k ln n`; a term is named when it gains
//! `ΔBIC ≥ 10` over the baseline (Kass & Raftery's "very strong") **and**
//! leaves a residual consistent with noise; "none" when the baseline is
//! consistent with noise and no term gains 10; otherwise "unexplained",
//! with the phases where the misfit is. The confidence is the BIC weight
//! `exp(−BIC/2)` of the verdict's hypothesis among all fitted.
//!
//! **Scope of this version** (said in every report, `untested`): only the
//! terms the fast parametric model represents are fitted (stage
//! overshoot, globe compliance, zonular pretension); terms that need the
//! full FE model are listed as untested.
//!
//! **Channels.** Beside Δx_P4−P1, the recording's P1 track (the x of the
//! P1 circle centre, which moves with the globe and not with the lens) is
//! fitted when the recording has one (`hypothesis::recording_channels`):
//! its σ is read from its own second differences with the detector's
//! systematic P1 error added in quadrature
//! (`hypothesis::P1_SYSTEMATIC_FLOOR_UM`), its offset is one more
//! nuisance (`p1_baseline`). It is what separates a globe or stage effect
//! (P1 moves) from one of the lens alone (P1 still). The misfit table,
//! the whiteness test and the χ² cover both channels; the gaps in µm are
//! the Δx channel's.

pub mod bench;
pub mod features;
pub mod hypothesis;
pub mod noise;
pub mod phases;
pub mod report_md;
pub mod run;
pub mod screen;

pub use run::{
    Candidate, Diagnosis, DiagnosisRequest, Verdict, diagnose, diagnose_with, diagnosis_fast_model,
};

/// Why a diagnosis could not run.
#[derive(Debug, thiserror::Error)]
pub enum DiagnosisError {
    #[error("effect term `{name}`: {reason}")]
    Term { name: String, reason: String },
    #[error("target: {0}")]
    Target(#[from] crate::fit::TargetError),
    #[error("model: {0}")]
    Model(#[from] crate::model::ModelError),
    #[error("fit: {0}")]
    Fit(#[from] crate::fit::FitError),
}
