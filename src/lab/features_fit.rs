//! A features fit's result on screen: per feature the target, the fitted
//! value and the error, then the parameters with their intervals
//! ([`super::fit_report`]). The fit itself is
//! `fit::feature_fit::fit_features`, started by the Fit panel on its job.

use super::features_target::{sigma_text, value_text};
use super::fit_report;
use crate::numbers::{self, fixed, with_unit};
use overshoot_core::fit::feature_fit::FeatureFitResult;

/// The result of a features fit: headline, feature table, parameters.
pub fn result_ui(ui: &mut egui::Ui, r: &FeatureFitResult) {
    fit_report::headline(ui, &r.report, r.wall_s, &r.model);
    ui.label(egui::RichText::new(&r.source).weak());
    let has_full = r.features.iter().any(|f| f.full_model.is_some());
    egui::Grid::new("features_fit_result")
        .striped(true)
        .show(ui, |ui| {
            ui.strong("feature");
            ui.strong("target");
            ui.strong("fitted");
            ui.strong("error");
            if has_full {
                ui.strong("full FE model");
            }
            ui.end_row();
            for f in &r.features {
                let missing = format!("the model's trace has no {}", f.name);
                ui.label(f.name);
                ui.label(value_text(f.target, f.unit))
                    .on_hover_text(format!("σ {}", sigma_text(f.sigma, f.unit)));
                numbers::label(ui, value_text(f.fitted, f.unit), &[(f.fitted, &missing)])
                    .on_hover_text(format!(
                        "at the fit's start (the scene's values): {}",
                        value_text(f.before, f.unit)
                    ));
                numbers::label(
                    ui,
                    with_unit(fixed(f.error_pct, 1), "%"),
                    &[(f.error_pct, &missing)],
                )
                .on_hover_text("100 (fitted − target) / |target|");
                if has_full {
                    let v = f.full_model.unwrap_or(f64::NAN);
                    numbers::label(ui, value_text(v, f.unit), &[(v, &missing)]);
                }
                ui.end_row();
            }
        });
    numbers::label(
        ui,
        format!(
            "largest |lens tilt| of the fitted motion: {} (the study's eq. 4 was fitted over ±4°)",
            with_unit(fixed(r.max_tilt_deg, 2), "°")
        ),
        &[(r.max_tilt_deg, "the fitted motion has no tilt history")],
    );
    ui.label("Parameters:");
    fit_report::table(ui, "features_fit_params", &r.report);
}
