//! Fit in the app: the same fit as `overshoot-cli fit` (`fit::scene_fit`),
//! on the lab's fast model, off the UI thread with progress and cancel.
//!
//! Choose the parameters (a checkbox each, bounds typed as the CLI's
//! `--param` ranges, checked by `ParamSpec::parse` and against the scene
//! by the core), the target (the recorded trace — whole, or a window of
//! the stop axis — or a features file, [`super::features_target`]), the search (from the scene's current values by
//! Levenberg–Marquardt, or the CLI's multi-start) and the intervals
//! (profile likelihood as the CLI, or Wald only: far fewer evaluations). The nuisances
//! `stop_offset_s` (±3 ms) and `dx_baseline` (±0.5 mm) are added as the
//! CLI adds them. The result: a table (value ± standard error, 95 %
//! interval, identifiability), correlations, χ²_red, the fitted trace over
//! the recording; Apply writes the values into the scene (one
//! `SetScene`, undone by Edit > Undo / Ctrl+Z), Export writes `fit.json`,
//! `residuals.csv`, `fitted_scene.toml` and `fit.png`, the CLI's set
//! (`fit::outputs::fit_files`, one atomic set).
//!
//! A features fit (`fit::feature_fit::fit_features`, as `overshoot-cli fit
//! --target features.json`) runs on the same job with the same progress
//! and cancel; it needs no recording and no nuisances, and it builds its
//! own fast model for the box of the chosen parameters (the core has no
//! entry point that takes the lab's; the build cannot be cancelled mid-way,
//! the cancel takes effect when the fit starts). Its result: per feature
//! target, fitted, error % ([`super::features_fit`]), and the parameters;
//! Export writes the CLI's `fit.json` (`outputs::feature_fit_json`),
//! `residuals.csv` (one row per feature) and `fitted_scene.toml`.

use super::features_target::FeaturesTarget;
use super::params::LiveParam;
use super::{features_fit, fit_report};
use crate::command::Command;
use crate::numbers::{fixed, sci, with_unit};
use crate::worker::{JobOutcome, JobProgress, JobSlot};
use overshoot_core::atomic_io::write_named_set_atomic;
use overshoot_core::fit::feature_fit::{
    FeatureFitRequest, FeatureFitResult, fit_features, fit_features_with,
};
use overshoot_core::fit::outputs;
use overshoot_core::fit::scene_fit::{
    EngineChoice, RecordedTarget, SceneFitRequest, SceneFitResult, fit_scene_with,
};
use overshoot_core::fit::scene_model::{BASELINE_KEY, STOP_OFFSET_KEY};
use overshoot_core::fit::{FitOptions, ParamSpec};
use overshoot_core::fsi::reduced::parametric::ParametricOptions;
use overshoot_core::model::{FastModel, ForwardOverrides};
use overshoot_core::scene::Scene;
use overshoot_core::scene::keys::get_si;
use overshoot_core::signal::Trace;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One parameter row of the fit.
#[derive(Clone, Debug)]
pub struct FitChoice {
    pub key: String,
    pub label: String,
    pub on: bool,
    /// The bounds as typed, `LO..HI UNIT` (the CLI's `--param` range).
    pub bounds: String,
}

/// Which samples the fit uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitWindow {
    /// Every analysed frame.
    Whole,
    /// From 5 ms before the stop to the end (the CLI's default).
    FromStop,
    /// A window of the stop axis (ms).
    Window { from_ms: f64, to_ms: f64 },
}

impl FitWindow {
    fn window_s(self) -> Option<(f64, f64)> {
        match self {
            FitWindow::Whole => None,
            FitWindow::FromStop => Some((-0.005, f64::INFINITY)),
            FitWindow::Window { from_ms, to_ms } => Some((from_ms * 1e-3, to_ms * 1e-3)),
        }
    }
}

/// What the fit is fitted to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FitTarget {
    /// The analysed recording's Δx on the stop axis.
    #[default]
    Recorded,
    /// The features of a `features.json` (e.g. the study's Table 2).
    Features,
}

/// A finished fit of either target.
pub enum FitOutcome {
    Trace(Box<SceneFitResult>),
    Features(Box<FeatureFitResult>),
}

/// What a fit needs from the lab.
pub struct FitInputs<'a> {
    pub scene: &'a Scene,
    pub target: Option<RecordedTarget>,
    pub fast: Option<Arc<FastModel>>,
    pub overrides: &'a ForwardOverrides,
    /// How a features fit builds its fast model (the lab's settings).
    pub fast_options: &'a ParametricOptions,
}

/// The fit panel.
pub struct FitPanel {
    pub choices: Vec<FitChoice>,
    pub target: FitTarget,
    pub features: FeaturesTarget,
    pub window: FitWindow,
    /// Multi-start over the box (the CLI's) instead of LM from the scene's values.
    pub multi_start: bool,
    /// The closing full FE run at the optimum (`fit --no-full-check` off).
    pub full_check: bool,
    /// Profile-likelihood 95 % intervals (the CLI's; off: Wald intervals).
    pub profiles: bool,
    job: JobSlot<Result<FitOutcome, String>>,
    result: Option<FitOutcome>,
    /// Counts replacements of `result` (the autosave's change key).
    result_generation: u64,
    error: Option<String>,
    pub export_dir: String,
    export_message: Option<Result<String, String>>,
}

impl Default for FitPanel {
    fn default() -> Self {
        Self {
            choices: Vec::new(),
            target: FitTarget::default(),
            features: FeaturesTarget::default(),
            window: FitWindow::FromStop,
            // the CLI's search: LM from the scene's 950 kPa alone ends in
            // a local minimum at 1.17 MPa on the bundled recording (truth
            // 95 kPa; `fit_recovers_the_bundled_modulus`)
            multi_start: true,
            full_check: false,
            // off by default: with profiles the fit on the default fast
            // model did not finish in 15 min (tests/lab_bench.rs)
            profiles: false,
            job: JobSlot::default(),
            result: None,
            result_generation: 0,
            error: None,
            export_dir: std::env::temp_dir()
                .join("overshoot-fit")
                .display()
                .to_string(),
            export_message: None,
        }
    }
}

/// A range as the CLI's `--param` writes it, in the live parameter's unit.
fn bounds_text(p: &LiveParam) -> String {
    let unit = match p.unit {
        "Pa·s" => "Pa*s",
        "°" => "deg",
        u => u,
    };
    let v = |si: f64| {
        let x = si / p.unit_si;
        format!("{}", (x * 1e6).round() / 1e6)
    };
    format!("{}..{} {unit}", v(p.lo_si), v(p.hi_si))
        .trim()
        .to_string()
}

impl FitPanel {
    /// Fill the parameter rows from the live parameters (once; the zonular
    /// modulus is on by default, as in the study's fit).
    pub fn ensure_choices(&mut self, params: &[LiveParam]) {
        if !self.choices.is_empty() {
            return;
        }
        self.choices = params
            .iter()
            .map(|p| FitChoice {
                key: p.key.clone(),
                label: p.label.clone(),
                on: p.key == "zonules.youngs_modulus",
                bounds: bounds_text(p),
            })
            .collect();
    }

    pub fn is_running(&self) -> bool {
        self.job.is_busy()
    }

    pub fn progress(&self) -> Option<JobProgress> {
        self.job.progress()
    }

    /// The result of a fit to the recorded trace.
    pub fn result(&self) -> Option<&SceneFitResult> {
        match self.result.as_ref()? {
            FitOutcome::Trace(r) => Some(r),
            FitOutcome::Features(_) => None,
        }
    }

    /// The result of a features fit.
    pub fn feature_result(&self) -> Option<&FeatureFitResult> {
        match self.result.as_ref()? {
            FitOutcome::Features(r) => Some(r),
            FitOutcome::Trace(_) => None,
        }
    }

    pub fn has_result(&self) -> bool {
        self.result.is_some()
    }

    /// The scene at the optimum of either fit.
    pub fn fitted_scene(&self) -> Option<&Scene> {
        Some(match self.result.as_ref()? {
            FitOutcome::Trace(r) => &r.fitted_scene,
            FitOutcome::Features(r) => &r.fitted_scene,
        })
    }

    fn report(&self) -> Option<(&overshoot_core::fit::FitReport, &str)> {
        Some(match self.result.as_ref()? {
            FitOutcome::Trace(r) => (&r.report, r.model.as_str()),
            FitOutcome::Features(r) => (&r.report, r.model.as_str()),
        })
    }

    /// A counter that changes whenever the result is replaced.
    pub fn result_generation(&self) -> u64 {
        self.result_generation
    }

    /// The result as `fit.json` (what Export writes).
    pub fn result_json(&self) -> Result<String, String> {
        let json = match self.result.as_ref().ok_or("no fit result")? {
            FitOutcome::Trace(r) => outputs::fit_json(r),
            FitOutcome::Features(r) => outputs::feature_fit_json(r),
        };
        serde_json::to_string_pretty(&json).map_err(|e| e.to_string())
    }

    /// One line: the fitted values (SI), χ²_red and the model.
    pub fn summary(&self) -> Option<String> {
        let (report, model) = self.report()?;
        let values: Vec<String> = report
            .params
            .iter()
            .map(|(k, p)| format!("{k} = {}", with_unit(sci(p.value, 4), p.unit)))
            .collect();
        let target = match self.target_of_result() {
            Some(FitTarget::Features) => ", features",
            _ => "",
        };
        Some(format!(
            "{} (χ²_red {}, {model} model{target})",
            values.join(", "),
            fixed(report.chi2_red, 3),
        ))
    }

    fn target_of_result(&self) -> Option<FitTarget> {
        Some(match self.result.as_ref()? {
            FitOutcome::Trace(_) => FitTarget::Recorded,
            FitOutcome::Features(_) => FitTarget::Features,
        })
    }

    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The fitted trace over the recording (stop axis, mm).
    pub fn fitted_trace(&self) -> Option<Trace> {
        let r = self.result()?;
        Some(Trace {
            t_s: r.times_from_stop_s.clone(),
            value_mm: r.fitted_mm.clone(),
        })
    }

    /// The parameter specs of the chosen rows, started at `scene`'s values,
    /// with the CLI's nuisances.
    pub fn specs(&self, scene: &Scene) -> Result<Vec<ParamSpec>, String> {
        let mut specs = self.scene_specs(scene)?;
        let nuisance = |t: String| ParamSpec::parse(&t).map(ParamSpec::nuisance);
        specs.push(nuisance(format!("{STOP_OFFSET_KEY}=-3ms..3ms")).map_err(|e| e.to_string())?);
        specs.push(nuisance(format!("{BASELINE_KEY}=-0.5mm..0.5mm")).map_err(|e| e.to_string())?);
        Ok(specs)
    }

    /// The parameter specs of the chosen rows, started at `scene`'s values
    /// (a features fit's: no nuisances).
    pub fn scene_specs(&self, scene: &Scene) -> Result<Vec<ParamSpec>, String> {
        let mut specs = Vec::new();
        for c in self.choices.iter().filter(|c| c.on) {
            let mut spec = ParamSpec::parse(&format!("{}={}", c.key, c.bounds))
                .map_err(|e| format!("{}: {e}", c.label))?;
            if let Ok(v) = get_si(scene, &c.key)
                && v >= spec.lo_si
                && v <= spec.hi_si
            {
                spec = spec.with_start(v).map_err(|e| e.to_string())?;
            }
            specs.push(spec);
        }
        if specs.is_empty() {
            return Err("choose at least one parameter to fit".into());
        }
        Ok(specs)
    }

    /// The search and interval options the panel's switches choose (the
    /// CLI's for a recording: the robust loss applies to trace targets).
    fn options(&self) -> FitOptions {
        let mut options = FitOptions::for_recording();
        if !self.multi_start {
            options.global = None;
        }
        options.profile = self.profiles;
        options
    }

    /// Start the fit of the chosen target (refused with a message when
    /// something is missing).
    pub fn start(&mut self, inputs: FitInputs<'_>, ctx: &egui::Context) {
        self.error = None;
        match self.target {
            FitTarget::Recorded => self.start_trace(inputs, ctx),
            FitTarget::Features => self.start_features(inputs, ctx),
        }
    }

    /// Start `work` on the panel's job (one fit at a time).
    fn spawn(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce(&crate::worker::JobContext) -> Result<FitOutcome, String> + Send + 'static,
    ) {
        let ctx = ctx.clone();
        self.job.start("fit", move || ctx.request_repaint(), work);
    }

    fn start_features(&mut self, inputs: FitInputs<'_>, ctx: &egui::Context) {
        let Some(target) = self.features.target().cloned() else {
            self.error = Some("no features file loaded: choose one, or Study Table 2".into());
            return;
        };
        let params = match self.scene_specs(inputs.scene) {
            Ok(p) => p,
            Err(e) => {
                self.error = Some(e);
                return;
            }
        };
        let request = FeatureFitRequest {
            scene: inputs.scene.clone(),
            scene_dir: None,
            params,
            target,
            overrides: inputs.overrides.clone(),
            allow_fast: true,
            refine_above: 0.02,
            full_check: self.full_check,
            options: self.options(),
            fast_options: inputs.fast_options.clone(),
        };
        // the lab's fast model when it is built (the parameters' boxes are
        // the lab's); otherwise the fit builds one for its own box
        let fast = inputs.fast;
        self.spawn(ctx, move |job| {
            let result = match fast {
                Some(fast) => {
                    let choice = EngineChoice::on_fast_model(fast);
                    job.report(0.0, "features fit on the fast model");
                    job.with_progress(0.0, 1.0, |p| fit_features_with(&request, choice, p))
                }
                None => {
                    job.report(0.0, "features fit: building the fast model for the box");
                    job.with_progress(0.0, 1.0, |p| fit_features(&request, p))
                }
            };
            result
                .map(|r| FitOutcome::Features(Box::new(r)))
                .map_err(|e| e.to_string())
        });
    }

    fn start_trace(&mut self, inputs: FitInputs<'_>, ctx: &egui::Context) {
        let Some(target) = inputs.target else {
            self.error = Some("no analysed recording: open one and let it be analysed".into());
            return;
        };
        let Some(fast) = inputs.fast else {
            self.error = Some(
                "the fast model is not built (Parameters > Build the fast model): a fit on the full FE model is not offered in the app (hours)".into(),
            );
            return;
        };
        let params = match self.specs(inputs.scene) {
            Ok(p) => p,
            Err(e) => {
                self.error = Some(e);
                return;
            }
        };
        let request = SceneFitRequest {
            scene: inputs.scene.clone(),
            scene_dir: None,
            params,
            target,
            window_s: self.window.window_s(),
            overrides: inputs.overrides.clone(),
            allow_fast: true,
            refine_above: 0.02,
            full_check: self.full_check,
            space_mapping: self.full_check,
            options: self.options(),
            fast_options: ParametricOptions::default(),
        };
        self.spawn(ctx, move |job| {
            let choice = EngineChoice::on_fast_model(fast);
            job.report(0.0, "fitting on the fast model");
            job.with_progress(0.0, 1.0, |p| fit_scene_with(&request, choice, p))
                .map(|r| FitOutcome::Trace(Box::new(r)))
                .map_err(|e| e.to_string())
        });
    }

    pub fn cancel(&mut self) {
        self.job.cancel();
    }

    /// Take in a finished fit.
    pub fn poll(&mut self) {
        match self.job.poll() {
            Some(JobOutcome::Done(Ok(r))) => {
                self.result = Some(r);
                self.result_generation += 1;
                self.error = None;
            }
            Some(JobOutcome::Done(Err(e))) | Some(JobOutcome::Lost(e)) => self.error = Some(e),
            None => {}
        }
    }

    /// Write the fit's files into `dir`, the set `overshoot-cli fit` writes
    /// (`fit.json`, `residuals.csv`, `fitted_scene.toml`, and `fit.png` for
    /// a trace fit; `fit::outputs`).
    pub fn export(&self, dir: &Path) -> Result<Vec<PathBuf>, String> {
        let files = match self.result.as_ref().ok_or("no fit result to export")? {
            FitOutcome::Trace(r) => outputs::fit_files(r),
            FitOutcome::Features(r) => outputs::feature_fit_files(r),
        }
        .map_err(|e| e.to_string())?;
        std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
        write_named_set_atomic(dir, files).map_err(|e| e.to_string())
    }

    /// The panel. `inputs` is what Run needs; `commands` receives Apply.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        inputs: FitInputs<'_>,
        offset_s: &mut f64,
        commands: &mut Vec<Command>,
    ) {
        ui.label("Parameters (bounds as `LO..HI UNIT`, like `overshoot-cli fit --param`):");
        let bounds_help = match self.target {
            FitTarget::Recorded => {
                "bounds of the search, with units; must lie inside the fast model's box"
            }
            FitTarget::Features => {
                "bounds of the search, with units; the features fit builds its fast model for this box"
            }
        };
        egui::Grid::new("fit_params").num_columns(2).show(ui, |ui| {
            for c in &mut self.choices {
                ui.checkbox(&mut c.on, &c.label)
                    .on_hover_text(format!("fit {} (scene key)", c.key));
                ui.add(egui::TextEdit::singleline(&mut c.bounds).desired_width(150.0))
                    .on_hover_text(bounds_help);
                ui.end_row();
            }
        });
        ui.horizontal(|ui| {
            ui.label("Target:");
            ui.selectable_value(&mut self.target, FitTarget::Recorded, "recorded trace")
                .on_hover_text("the analysed recording's Δx P4−P1 on the stop axis, each frame weighted by the detector's σ");
            if ui
                .selectable_label(self.target == FitTarget::Features, "features file…")
                .on_hover_text("overshoot features with σ from a features.json (e.g. the study's Table 2), as `overshoot-cli fit --target features.json`")
                .clicked()
            {
                self.target = FitTarget::Features;
                if self.features.target().is_none() {
                    commands.push(Command::OpenFeaturesDialog);
                }
            }
        });
        match self.target {
            FitTarget::Recorded => self.window_ui(ui),
            FitTarget::Features => self.features.ui(ui, commands),
        }
        self.options_ui(ui);
        let can_run = match self.target {
            FitTarget::Recorded => inputs.fast.is_some(),
            FitTarget::Features => self.features.target().is_some(),
        };
        let (hover, disabled_hover) = match self.target {
            FitTarget::Recorded => (
                "fit the chosen parameters to the recorded Δx on the fast model",
                "needs the fast model: build it first (Parameters tab)",
            ),
            FitTarget::Features => (
                "fit the chosen parameters to the features; it first builds a fast model for the box of the chosen parameters with the lab's settings (as long as the lab's own build: tens of seconds or more, BENCHMARKS.md), as the CLI does",
                "needs a features file: choose one, or Study Table 2",
            ),
        };
        ui.horizontal(|ui| {
            if let Some(p) = self.job.progress() {
                ui.add(
                    egui::ProgressBar::new(p.fraction as f32)
                        .desired_width(160.0)
                        .text(format!("{} ({:.0} s)", p.stage, p.elapsed_secs)),
                );
                if ui
                    .add_enabled(!self.job.is_cancelling(), egui::Button::new("Cancel fit"))
                    .clicked()
                {
                    self.cancel();
                }
            } else if ui
                .add_enabled(can_run, egui::Button::new("Run fit"))
                .on_hover_text(hover)
                .on_disabled_hover_text(disabled_hover)
                .clicked()
            {
                let ctx = ui.ctx().clone();
                self.start(inputs, &ctx);
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, format!("fit: {e}"));
        }
        self.result_ui(ui, offset_s, commands);
    }

    /// Which samples of the recorded trace the fit uses.
    fn window_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Samples:");
            ui.selectable_value(&mut self.window, FitWindow::Whole, "whole trace")
                .on_hover_text("every analysed frame");
            ui.selectable_value(&mut self.window, FitWindow::FromStop, "from the stop")
                .on_hover_text("from 5 ms before the stop to the end (the CLI's default)");
            let is_window = matches!(self.window, FitWindow::Window { .. });
            if ui.selectable_label(is_window, "window").clicked() && !is_window {
                self.window = FitWindow::Window {
                    from_ms: -5.0,
                    to_ms: 60.0,
                };
            }
        });
        if let FitWindow::Window { from_ms, to_ms } = &mut self.window {
            ui.horizontal(|ui| {
                ui.add(egui::DragValue::new(from_ms).suffix(" ms").speed(0.5));
                ui.label("…");
                ui.add(egui::DragValue::new(to_ms).suffix(" ms").speed(0.5));
                ui.label("(t − t_stop)");
            });
        }
    }

    /// The search, interval and closing-check switches.
    fn options_ui(&mut self, ui: &mut egui::Ui) {
        ui.checkbox(
            &mut self.multi_start,
            "multi-start search (the CLI's; many evaluations)",
        )
        .on_hover_text(
            "off: Levenberg–Marquardt from the scene's current values (a few dozen evaluations)",
        );
        ui.checkbox(&mut self.profiles, "profile-likelihood intervals (the CLI's)")
            .on_hover_text("off: Wald intervals from the covariance only (far fewer evaluations; the 95 % column then shows the Wald interval)");
        ui.checkbox(&mut self.full_check, "closing full FE run at the optimum")
            .on_hover_text("one full finite-element run at the optimum (≈ 25 s on the coarse preset; it cannot be cancelled mid-run); refines with the full model when the fast one is > 2 % off");
    }

    fn result_ui(&mut self, ui: &mut egui::Ui, offset_s: &mut f64, commands: &mut Vec<Command>) {
        let Some(outcome) = &self.result else { return };
        ui.separator();
        let (scene, stop_offset) = match outcome {
            FitOutcome::Trace(r) => {
                fit_report::headline(ui, &r.report, r.wall_s, &r.model);
                fit_report::table(ui, "fit_result", &r.report);
                (&r.fitted_scene, r.report.nuisance.get(STOP_OFFSET_KEY))
            }
            FitOutcome::Features(r) => {
                features_fit::result_ui(ui, r);
                (&r.fitted_scene, None)
            }
        };
        let mut apply = false;
        let mut export = false;
        ui.horizontal(|ui| {
            apply = ui
                .button("Apply to scene")
                .on_hover_text("write the fitted values into the scene and the fitted stop offset into the lab's alignment (Edit > Undo / Ctrl+Z undoes the scene change)")
                .clicked();
            ui.add(egui::TextEdit::singleline(&mut self.export_dir).desired_width(180.0))
                .on_hover_text("folder Export writes fit.json, residuals.csv and fitted_scene.toml into");
            export = ui.button("Export").clicked();
        });
        if apply {
            let scene = scene.clone();
            if let Some(p) = stop_offset {
                *offset_s = p.value;
            }
            commands.push(Command::SetScene {
                scene: Box::new(scene),
                change: "fitted values applied".into(),
            });
        }
        if export {
            self.export_message =
                Some(self.export(Path::new(self.export_dir.trim())).map(|files| {
                    format!("wrote {} files to {}", files.len(), self.export_dir.trim())
                }));
        }
        super::outcome::outcome_label(ui, "export", self.export_message.as_ref());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lab::fast_model::default_ranges;
    use crate::lab::params::live_params;

    #[test]
    fn every_prefilled_range_parses_as_the_cli_would() {
        let scene = Scene::porcine_default();
        let mut panel = FitPanel::default();
        panel.ensure_choices(&live_params(&scene, &default_ranges(&scene)));
        for c in &mut panel.choices {
            c.on = true;
        }
        let specs = panel.specs(&scene).expect("every row parses");
        assert_eq!(specs.len(), panel.choices.len() + 2);
        panel.choices[0].bounds = "10 kPa..2 parsecs".into();
        let e = panel.specs(&scene).unwrap_err();
        assert!(e.contains("unknown unit"), "{e}");
    }
}
