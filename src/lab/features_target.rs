//! The Fit panel's features target: a `features.json` of named overshoot
//! features with σ (`fit::feature_target`, the file `overshoot-cli fit
//! --target features.json` reads), chosen with the app's file dialog
//! (`Command::OpenFeaturesDialog`) or the bundled study Table 2
//! (`assets/study_table2_features.json`). A refused file shows the core's
//! message and leaves no target loaded. Values are shown in the feature's
//! unit, times in ms.

use crate::command::Command;
use crate::numbers::{fixed, signed, with_unit};
use overshoot_core::fit::feature_target::FeatureTarget;
use std::path::{Path, PathBuf};

/// The bundled study Table 2, relative to the source checkout.
pub const TABLE2_FILE: &str = "assets/study_table2_features.json";

/// Where the bundled Table 2 lives in this source checkout.
pub fn bundled_table2() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(TABLE2_FILE)
}

/// A feature value in `unit` (the feature's, as in `features.json`) as
/// shown: times in ms, Y_peak with its sign, "—" when missing.
pub fn value_text(v: f64, unit: &str) -> String {
    match unit {
        "mm" => with_unit(signed(v, 4), "mm"),
        _ => sigma_text(v, unit),
    }
}

/// An uncertainty (or any unsigned value) in `unit`, as [`value_text`]
/// without the sign.
pub fn sigma_text(v: f64, unit: &str) -> String {
    match unit {
        "s" => with_unit(fixed(v * 1e3, 2), "ms"),
        "mm" => with_unit(fixed(v, 4), "mm"),
        "Hz" => with_unit(fixed(v, 1), "Hz"),
        _ => fixed(v, 3),
    }
}

/// The loaded features file, or why it was refused.
#[derive(Default)]
pub struct FeaturesTarget {
    path: Option<PathBuf>,
    target: Option<FeatureTarget>,
    error: Option<String>,
}

impl FeaturesTarget {
    /// Read and check `path` (the core's `FeatureTarget::parse`).
    pub fn load(&mut self, path: &Path) {
        let parsed = std::fs::read_to_string(path)
            .map_err(|e| format!("reading {}: {e}", path.display()))
            .and_then(|text| {
                FeatureTarget::parse(&text)
                    .map_err(|e| format!("features target {}: {e}", path.display()))
            });
        self.path = Some(path.to_path_buf());
        match parsed {
            Ok(t) => {
                self.target = Some(t);
                self.error = None;
            }
            Err(e) => {
                self.target = None;
                self.error = Some(e);
            }
        }
    }

    pub fn target(&self) -> Option<&FeatureTarget> {
        self.target.as_ref()
    }

    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The file's buttons, its source and its features (target ± σ).
    pub fn ui(&mut self, ui: &mut egui::Ui, commands: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            if ui
                .button("Choose a features file…")
                .on_hover_text("a features.json (name, value, σ, unit per feature), as `overshoot-cli fit --target` reads")
                .clicked()
            {
                commands.push(Command::OpenFeaturesDialog);
            }
            if ui
                .button("Study Table 2")
                .on_hover_text(format!("the bundled {TABLE2_FILE}: the study's experimental Y_peak, t½, t¼ (σ assumed: the study gives none; docs/fits.md)"))
                .clicked()
            {
                self.load(&bundled_table2());
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
            return;
        }
        let Some(t) = &self.target else {
            ui.label(egui::RichText::new("no features file loaded").weak());
            return;
        };
        if let Some(p) = &self.path {
            let name = p.file_name().map_or_else(
                || p.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            );
            ui.label(egui::RichText::new(name).strong())
                .on_hover_text(format!("{}\nsource: {}", p.display(), t.source));
        }
        ui.label(format!(
            "sign convention of Y_peak: {}",
            match t.sign {
                overshoot_core::fit::feature_target::SignConvention::Study =>
                    "the study's (P4 − P1)",
                overshoot_core::fit::feature_target::SignConvention::Overshoot =>
                    "this project's Δx",
            }
        ));
        egui::Grid::new("features_target")
            .striped(true)
            .show(ui, |ui| {
                ui.strong("feature");
                ui.strong("target");
                ui.strong("σ");
                ui.end_row();
                for f in &t.features {
                    let unit = f.name.unit();
                    ui.label(f.name.label());
                    ui.label(value_text(f.value, unit));
                    ui.label(sigma_text(f.sigma, unit));
                    ui.end_row();
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_table2_loads_and_a_bad_file_shows_the_core_message() {
        let mut t = FeaturesTarget::default();
        t.load(&bundled_table2());
        assert_eq!(
            t.target().map(|t| t.features.len()),
            Some(3),
            "{:?}",
            t.error()
        );
        let dir = std::env::temp_dir().join(format!("overshoot-features-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.json");
        std::fs::write(
            &bad,
            r#"{"sign_convention":"study","features":[{"name":"t_half","value":15.8,"sigma":0.5,"unit":"ms"}]}"#,
        )
        .unwrap();
        t.load(&bad);
        assert!(t.target().is_none());
        let e = t.error().unwrap();
        assert!(e.contains("unit 'ms'"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(value_text(0.0158, "s"), "15.80 ms");
        assert_eq!(value_text(-0.2621, "mm"), "-0.2621 mm");
        assert_eq!(value_text(f64::NAN, "s"), "—");
        assert_eq!(sigma_text(0.0026, "mm"), "0.0026 mm");
    }
}
