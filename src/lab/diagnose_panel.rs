//! Diagnose in the app: `diagnosis::diagnose_with` on the lab's fast model
//! (the same request as `overshoot-cli diagnose` with its defaults: the
//! zonular modulus and the damping minimum free, every registry term a
//! candidate), off the UI thread with progress and cancel.
//!
//! Shows the verdict, the "where" plot (the baseline residual's
//! standardised excess z per phase and channel, red = significant), the
//! ranked candidates with their gap before/after as bars, and for each
//! fitted candidate "Add this effect", which writes its fitted values into
//! the scene (one `SetScene`; the preview reruns on the new scene).
//! Export writes `diagnosis.json` (the CLI's file; `report.md` and the
//! PNGs are not written by the app yet). The full-model screening of the
//! terms the fast model cannot carry is off by default here (≈ 11 full FE
//! runs); switched off they are listed as untested, as with
//! `diagnose --no-full-screening`.

use crate::command::Command;
use crate::numbers::{self, fixed, interval, sci, with_unit};
use crate::worker::{JobOutcome, JobProgress, JobSlot};
use egui::Color32;
use egui_plot::{Bar, BarChart, Legend, Plot};
use overshoot_core::atomic_io::write_named_set_atomic;
use overshoot_core::diagnosis::report_md::diagnosis_files;
use overshoot_core::diagnosis::{Candidate, Diagnosis, DiagnosisRequest, diagnose_with};
use overshoot_core::fit::ParamSpec;
use overshoot_core::fit::scene_fit::RecordedTarget;
use overshoot_core::model::{FastModel, ForwardOverrides};
use overshoot_core::scene::Scene;
use overshoot_core::scene::keys::set_si_all;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const NO_CONFIDENCE: &str = "no BIC weight: no hypothesis was fitted";
const NO_INTERVAL: &str = "the interval could not be computed";

/// What a diagnosis needs from the lab.
pub struct DiagnoseInputs<'a> {
    pub scene: &'a Scene,
    pub target: Option<RecordedTarget>,
    pub fast: Option<Arc<FastModel>>,
    pub overrides: &'a ForwardOverrides,
}

/// The diagnosis panel.
pub struct DiagnosePanel {
    /// Screen the full-model terms (≈ 11 full FE runs).
    pub full_screening: bool,
    /// Correct the fast model by one full FE run at the baseline before
    /// the candidates are fitted (`DiagnosisRequest::space_mapping`).
    pub space_mapping: bool,
    /// Registry names to test; empty = all.
    pub candidates: Vec<String>,
    /// The baseline's free values as `KEY=LO..HI UNIT`; empty = the
    /// CLI's default (the zonular modulus and the damping minimum).
    pub baseline: Vec<String>,
    job: JobSlot<Result<Diagnosis, String>>,
    result: Option<Diagnosis>,
    /// Counts replacements of `result` (the autosave's change key).
    result_generation: u64,
    error: Option<String>,
    pub export_dir: String,
    /// The recording and scene the last diagnosis ran on (for the report).
    ran_on: (String, String),
    export_message: Option<Result<String, String>>,
}

impl Default for DiagnosePanel {
    fn default() -> Self {
        Self {
            full_screening: false,
            space_mapping: true,
            candidates: Vec::new(),
            baseline: Vec::new(),
            job: JobSlot::default(),
            result: None,
            result_generation: 0,
            error: None,
            export_dir: std::env::temp_dir()
                .join("overshoot-diagnosis")
                .display()
                .to_string(),
            export_message: None,
            ran_on: (String::new(), String::new()),
        }
    }
}

/// The scene with a candidate's fitted values set.
pub fn scene_with(scene: &Scene, c: &Candidate) -> Result<Scene, String> {
    let values: Vec<(&str, f64)> = c
        .params
        .iter()
        .map(|(k, p)| (k.as_str(), p.value))
        .collect();
    set_si_all(scene, &values).map_err(|e| e.to_string())
}

impl DiagnosePanel {
    pub fn is_running(&self) -> bool {
        self.job.is_busy()
    }

    pub fn progress(&self) -> Option<JobProgress> {
        self.job.progress()
    }

    pub fn result(&self) -> Option<&Diagnosis> {
        self.result.as_ref()
    }

    /// A counter that changes whenever the result is replaced.
    pub fn result_generation(&self) -> u64 {
        self.result_generation
    }

    /// The result as `diagnosis.json` (what Export writes).
    pub fn result_json(&self) -> Result<String, String> {
        let d = self.result.as_ref().ok_or("no diagnosis")?;
        serde_json::to_string_pretty(d).map_err(|e| e.to_string())
    }

    /// One line: the verdict and its confidence.
    pub fn summary(&self) -> Option<String> {
        let v = &self.result.as_ref()?.verdict;
        Some(format!(
            "{} (confidence {}): {}",
            v.effect,
            with_unit(fixed(v.confidence * 100.0, 0), "%"),
            v.reason
        ))
    }

    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    pub fn start(&mut self, inputs: DiagnoseInputs<'_>, ctx: &egui::Context) {
        self.error = None;
        let Some(target) = inputs.target else {
            self.error = Some("no analysed recording: open one and let it be analysed".into());
            return;
        };
        self.ran_on = (target.source.clone(), inputs.scene.name.clone());
        let Some(fast) = inputs.fast else {
            self.error =
                Some("the fast model is not built (Parameters > Build the fast model)".into());
            return;
        };
        let mut request = DiagnosisRequest::new(inputs.scene.clone(), target);
        if !self.baseline.is_empty() {
            let parsed: Result<Vec<ParamSpec>, String> = self
                .baseline
                .iter()
                .map(|t| ParamSpec::parse(t).map_err(|e| format!("baseline {t}: {e}")))
                .collect();
            match parsed {
                Ok(b) => request.baseline = b,
                Err(e) => {
                    self.error = Some(e);
                    return;
                }
            }
        }
        request.overrides = inputs.overrides.clone();
        request.full_screening = self.full_screening;
        request.space_mapping = self.space_mapping;
        request.candidates = self.candidates.clone();
        let repaint = {
            let ctx = ctx.clone();
            move || ctx.request_repaint()
        };
        self.job.start("diagnose", repaint, move |job| {
            job.report(0.0, "diagnosis: baseline fit");
            job.with_progress(0.0, 1.0, |p| diagnose_with(&request, &fast, p))
                .map_err(|e| e.to_string())
        });
    }

    pub fn cancel(&mut self) {
        self.job.cancel();
    }

    pub fn poll(&mut self) {
        match self.job.poll() {
            Some(JobOutcome::Done(Ok(d))) => {
                self.result = Some(d);
                self.result_generation += 1;
                self.error = None;
            }
            Some(JobOutcome::Done(Err(e))) | Some(JobOutcome::Lost(e)) => self.error = Some(e),
            None => {}
        }
    }

    /// Write the diagnosis's report into `dir`, the set `overshoot-cli
    /// diagnose` writes (`report.md`, `traces.png`, `where.png`,
    /// `diagnosis.json`; `diagnosis::report_md`); the path of `report.md`.
    pub fn export(&self, dir: &Path) -> Result<PathBuf, String> {
        let d = self.result.as_ref().ok_or("no diagnosis to export")?;
        let (target, scene) = &self.ran_on;
        let files = diagnosis_files(d, target, scene).map_err(|e| e.to_string())?;
        std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
        write_named_set_atomic(dir, files).map_err(|e| e.to_string())?;
        Ok(dir.join("report.md"))
    }

    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        inputs: DiagnoseInputs<'_>,
        commands: &mut Vec<Command>,
    ) {
        let scene = inputs.scene;
        ui.checkbox(&mut self.full_screening, "screen the full-model terms (≈ 11 full FE runs)")
            .on_hover_text("off: the terms the fast model cannot carry (rotation centre, vitreous viscosity, vitreous gel, lens thickness, IOP, geometric nonlinearity) are listed as untested");
        ui.checkbox(&mut self.space_mapping, "correct the fast model at the baseline (1 full FE run)")
            .on_hover_text("one full FE run at the baseline's optimum; every candidate is then fitted on the fast model plus the full model's difference there, so no term gains by fitting the fast model's own error");
        ui.horizontal(|ui| {
            if let Some(p) = self.job.progress() {
                ui.add(
                    egui::ProgressBar::new(p.fraction as f32)
                        .desired_width(160.0)
                        .text(format!("{} ({:.0} s)", p.stage, p.elapsed_secs)),
                );
                if ui
                    .add_enabled(
                        !self.job.is_cancelling(),
                        egui::Button::new("Cancel diagnosis"),
                    )
                    .clicked()
                {
                    self.cancel();
                }
            } else if ui
                .add_enabled(inputs.fast.is_some(), egui::Button::new("Run diagnosis"))
                .on_hover_text(
                    "where, which and how much of the gap between the scene and the recording",
                )
                .on_disabled_hover_text("needs the fast model: build it first (Parameters tab)")
                .clicked()
            {
                let ctx = ui.ctx().clone();
                self.start(inputs, &ctx);
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, format!("diagnosis: {e}"));
        }
        self.result_ui(ui, scene, commands);
    }

    fn result_ui(&mut self, ui: &mut egui::Ui, scene: &Scene, commands: &mut Vec<Command>) {
        let Some(d) = &self.result else { return };
        ui.separator();
        numbers::label(
            ui,
            egui::RichText::new(format!(
                "Verdict: {} (confidence {})",
                d.verdict.effect,
                fixed(d.verdict.confidence, 2)
            ))
            .strong()
            .size(15.0),
            &[(d.verdict.confidence, NO_CONFIDENCE)],
        );
        ui.label(&d.verdict.reason);
        for (k, p) in &d.verdict.params {
            numbers::label(
                ui,
                format!(
                    "{k} = {} (95 % {})",
                    with_unit(sci(p.value, 5), p.unit),
                    with_unit(interval(p.ci95[0], p.ci95[1], |v| sci(v, 4)), p.unit)
                ),
                &[(p.ci95[0], NO_INTERVAL), (p.ci95[1], NO_INTERVAL)],
            );
        }
        numbers::label(
            ui,
            format!(
                "{} samples · measured noise {} × the detector's σ · baseline gap {} · {} evaluations, {} s",
                d.n_data,
                fixed(d.noise_scale, 2),
                with_unit(fixed(d.baseline.gap_after_um, 2), "µm"),
                d.evaluations,
                fixed(d.wall_s, 1)
            ),
            &[
                (d.noise_scale, "too few samples for the noise scale"),
                (d.baseline.gap_after_um, "the baseline fit has no gap"),
            ],
        );
        ui.label("Where: the baseline residual's excess z per phase (red = significant)");
        let bars: Vec<Bar> = d
            .where_
            .iter()
            .enumerate()
            // a bar's hover shows its value: a missing one is left out
            .filter(|(_, w)| w.z.is_finite())
            .map(|(i, w)| {
                Bar::new(i as f64, w.z)
                    .name(format!("{} {}", w.channel, w.phase.name()))
                    .fill(if w.significant {
                        Color32::from_rgb(210, 50, 50)
                    } else {
                        Color32::from_rgb(120, 150, 200)
                    })
            })
            .collect();
        Plot::new("diagnosis_where")
            .height(110.0)
            .y_axis_label("z")
            .x_axis_formatter({
                let names: Vec<String> = d
                    .where_
                    .iter()
                    .map(|w| format!("{} {}", w.channel, w.phase.name()))
                    .collect();
                move |m, _| {
                    names
                        .get(m.value.round() as usize)
                        .cloned()
                        .unwrap_or_default()
                }
            })
            .show(ui, |p| p.bar_chart(BarChart::new("z per phase", bars)));
        ui.label("Which: candidates ranked by ΔBIC, gap before -> after (µm)");
        let n = d.ranking.len();
        let before: Vec<Bar> = d
            .ranking
            .iter()
            .enumerate()
            .filter(|(_, c)| c.gap_before_um.is_finite())
            .map(|(i, c)| Bar::new(i as f64 - 0.2, c.gap_before_um).width(0.35))
            .collect();
        let after: Vec<Bar> = d
            .ranking
            .iter()
            .enumerate()
            .filter(|(_, c)| c.gap_after_um.is_finite())
            .map(|(i, c)| Bar::new(i as f64 + 0.2, c.gap_after_um).width(0.35))
            .collect();
        let names: Vec<String> = d.ranking.iter().map(|c| c.effect.clone()).collect();
        Plot::new("diagnosis_gaps")
            .height(120.0)
            .legend(Legend::default())
            .y_axis_label("gap (µm)")
            .include_x(-0.5)
            .include_x(n as f64 - 0.5)
            .x_axis_formatter(move |m, _| {
                names
                    .get(m.value.round() as usize)
                    .cloned()
                    .unwrap_or_default()
            })
            .show(ui, |p| {
                p.bar_chart(
                    BarChart::new("gap before", before).color(Color32::from_rgb(150, 150, 150)),
                );
                p.bar_chart(
                    BarChart::new("gap after", after).color(Color32::from_rgb(230, 120, 20)),
                );
            });
        let mut add = None;
        egui::Grid::new("diagnosis_ranking")
            .striped(true)
            .show(ui, |ui| {
                ui.strong("effect");
                ui.strong("ΔBIC");
                ui.strong("gap (µm)");
                ui.strong("consistent");
                ui.strong("");
                ui.end_row();
                for (i, c) in d.ranking.iter().enumerate() {
                    ui.label(&c.effect)
                        .on_hover_text(format!("engine: {}", c.engine));
                    numbers::label(
                        ui,
                        fixed(c.delta_bic, 1),
                        &[(c.delta_bic, "this hypothesis has no BIC (its fit failed)")],
                    );
                    numbers::label(
                        ui,
                        format!(
                            "{} -> {}",
                            fixed(c.gap_before_um, 2),
                            fixed(c.gap_after_um, 2)
                        ),
                        &[
                            (c.gap_before_um, "no gap before"),
                            (c.gap_after_um, "no gap after (its fit failed)"),
                        ],
                    );
                    ui.label(if c.consistent_with_noise { "yes" } else { "no" });
                    if ui
                        .add_enabled(!c.params.is_empty(), egui::Button::new("Add this effect"))
                        .on_hover_text("write this candidate's fitted values into the scene")
                        .clicked()
                    {
                        add = Some(i);
                    }
                    ui.end_row();
                }
            });
        for u in &d.untested {
            ui.label(
                egui::RichText::new(format!("not tested: {} ({})", u.effect, u.reason)).weak(),
            );
        }
        if let Some(i) = add {
            let c = &d.ranking[i];
            match scene_with(scene, c) {
                Ok(s) => commands.push(Command::SetScene {
                    scene: Box::new(s),
                    change: format!("effect {} added with its fitted values", c.effect),
                }),
                Err(e) => self.error = Some(format!("cannot add {}: {e}", c.effect)),
            }
        }
        let mut export = false;
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.export_dir).desired_width(200.0))
                .on_hover_text(
                    "folder Export writes the report into (report.md, traces.png, where.png, diagnosis.json: what overshoot-cli diagnose writes)",
                );
            export = ui.button("Export diagnosis").clicked();
        });
        if export {
            self.export_message = Some(
                self.export(Path::new(self.export_dir.trim()))
                    .map(|p| format!("wrote {}", p.display())),
            );
        }
        super::outcome::outcome_label(ui, "export", self.export_message.as_ref());
    }
}
