//! Result keys and published reference values.
//!
//! A run yields flat result keys, the same paths as in `summary.json`:
//! `forces.<group>.drag_n_per_m` / `lift_n_per_m` (value **at the end** of
//! a transient run, or of the steady solution), `probes.<name>.u_x_m`,
//! `u_y_m`, `v_x_m_s`, `v_y_m_s` (end values), `lens.peak_dec_mm` and
//! `lens.peak_tilt_deg` (the signed value of largest magnitude). A case
//! file's `[[references]]` name one key, a value and a relative tolerance;
//! unknown keys are refused at load time with the list of available ones.

use std::collections::BTreeMap;

use super::build::{Ctx, ForceGroup, Reference};
use super::error::CaseError;
use super::format::CaseFile;
use crate::fsi::params::FsiParams;

/// The result keys a case will produce.
pub fn available_keys(groups: &[ForceGroup], params: &FsiParams) -> Vec<String> {
    let mut keys = Vec::new();
    for g in groups {
        for k in ["drag_n_per_m", "lift_n_per_m"] {
            keys.push(format!("forces.{}.{k}", g.name));
        }
    }
    for p in &params.probes {
        for k in ["u_x_m", "u_y_m", "v_x_m_s", "v_y_m_s"] {
            keys.push(format!("probes.{}.{k}", p.name));
        }
    }
    if params.lens.is_some() {
        keys.push("lens.peak_dec_mm".into());
        keys.push("lens.peak_tilt_deg".into());
    }
    keys
}

pub(super) fn check_keys(
    ctx: &Ctx,
    file: &CaseFile,
    groups: &[ForceGroup],
    params: &FsiParams,
) -> Result<Vec<Reference>, CaseError> {
    let keys = available_keys(groups, params);
    file.references
        .iter()
        .enumerate()
        .map(|(i, r)| {
            if !keys.contains(&r.quantity) {
                return Err(ctx.invalid(
                    &format!("references[{i}].quantity"),
                    format!(
                        "`{}` is not a result of this case (available: {})",
                        r.quantity,
                        keys.join(", ")
                    ),
                ));
            }
            if !(r.tolerance > 0.0 && r.value.is_finite()) {
                return Err(ctx.invalid(
                    &format!("references[{i}].tolerance"),
                    "tolerance must be > 0 (relative) and value finite",
                ));
            }
            Ok(Reference {
                quantity: r.quantity.clone(),
                value: r.value,
                tolerance: r.tolerance,
                source: r.source.clone(),
            })
        })
        .collect()
}

/// One result beside its reference.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReferenceCheck {
    pub quantity: String,
    pub computed: f64,
    pub reference: f64,
    /// (computed − reference) / |reference|.
    pub relative_error: f64,
    pub tolerance: f64,
    pub within_tolerance: bool,
    pub source: String,
}

impl std::fmt::Display for ReferenceCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // six significant digits also for small values (forces of 1e-5 N/m)
        let computed = if self.computed.abs() >= 1e-2 {
            format!("{:.6}", self.computed)
        } else {
            format!("{:.6e}", self.computed)
        };
        write!(
            f,
            "{} {computed} vs {} ({:+.2} %, tolerance {} %){}",
            self.quantity,
            self.reference,
            100.0 * self.relative_error,
            100.0 * self.tolerance,
            if self.within_tolerance {
                ""
            } else {
                "  OUTSIDE"
            }
        )
    }
}

/// Compares the results with the references.
pub fn compare(values: &BTreeMap<String, f64>, refs: &[Reference]) -> Vec<ReferenceCheck> {
    refs.iter()
        .map(|r| {
            let computed = values.get(&r.quantity).copied().unwrap_or(f64::NAN);
            let relative_error = (computed - r.value) / r.value.abs().max(1e-300);
            ReferenceCheck {
                quantity: r.quantity.clone(),
                computed,
                reference: r.value,
                relative_error,
                tolerance: r.tolerance,
                // NaN (missing) is never within tolerance
                within_tolerance: relative_error.abs() <= r.tolerance,
                source: r.source.clone(),
            }
        })
        .collect()
}
