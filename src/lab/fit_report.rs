//! A fit report on screen, for the trace and the features fits alike:
//! the headline (χ²_red, R², evaluations, time, model), the parameter
//! table (value ± standard error, 95 % interval, identifiability), the
//! correlations and the warnings. Numbers the core could not compute
//! (NaN) are "—" with the reason on hover ([`crate::numbers`]).

use crate::numbers::{self, fixed, interval, sci, with_unit};
use overshoot_core::fit::FitReport;

/// Why χ²_red is missing: it is χ² over the degrees of freedom.
pub const NO_DOF: &str = "no degrees of freedom (as many free parameters as data points)";
const NO_R2: &str = "R² is undefined (the data have no spread)";
const NO_STDERR: &str = "the covariance could not be formed (the Jacobian is singular)";
const NO_INTERVAL: &str =
    "no interval: the profile did not reach the threshold and the covariance is singular";
const NO_IDENTIFIABILITY: &str = "the identifiability could not be computed";
const NO_CORRELATION: &str = "the covariance could not be formed";

/// The headline of a report: χ²_red, R², evaluations, wall time, model.
pub fn headline(ui: &mut egui::Ui, rep: &FitReport, wall_s: f64, model: &str) {
    let text = format!(
        "χ²_red {} · R² {} · {} evaluations · {} s · model: {model}",
        fixed(rep.chi2_red, 3),
        fixed(rep.r2, 4),
        rep.evaluations,
        fixed(wall_s, 1),
    );
    numbers::label(
        ui,
        egui::RichText::new(text).strong(),
        &[(rep.chi2_red, NO_DOF), (rep.r2, NO_R2)],
    );
}

/// The parameter table, the correlations and the warnings of `rep`.
pub fn table(ui: &mut egui::Ui, id: &str, rep: &FitReport) {
    egui::Grid::new(id).striped(true).show(ui, |ui| {
        ui.strong("parameter");
        ui.strong("value ± σ (SI)");
        ui.strong("95 %");
        ui.strong("identifiability");
        ui.end_row();
        for key in &rep.order {
            let Some(p) = rep.param(key) else { continue };
            ui.label(key);
            numbers::label(
                ui,
                with_unit(
                    format!("{} ± {}", sci(p.value, 5), sci(p.stderr, 2)),
                    p.unit,
                ),
                &[(p.stderr, NO_STDERR)],
            );
            let (ci, kind) = if p.ci95.iter().all(|v| v.is_finite()) {
                (p.ci95, "profile likelihood")
            } else {
                (p.ci95_wald, "Wald (from the covariance)")
            };
            numbers::label(
                ui,
                with_unit(interval(ci[0], ci[1], |v| sci(v, 4)), p.unit),
                &[(ci[0], NO_INTERVAL), (ci[1], NO_INTERVAL)],
            )
            .on_hover_text(format!("95 % interval: {kind}"));
            numbers::label(
                ui,
                fixed(p.identifiability, 2),
                &[(p.identifiability, NO_IDENTIFIABILITY)],
            );
            ui.end_row();
        }
    });
    if rep.order.len() > 1 {
        ui.collapsing("correlations", |ui| {
            egui::Grid::new(format!("{id}_corr")).show(ui, |ui| {
                for (i, row) in rep.correlation.iter().enumerate() {
                    ui.label(rep.order.get(i).map_or("", String::as_str));
                    for &v in row {
                        numbers::label(ui, numbers::signed(v, 2), &[(v, NO_CORRELATION)]);
                    }
                    ui.end_row();
                }
            });
        });
    }
    for w in rep.warning_messages() {
        ui.colored_label(
            egui::Color32::from_rgb(190, 110, 0),
            format!("warning: {w}"),
        );
    }
}
