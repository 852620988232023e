//! The bottom timeline panel: Run / Cancel with progress, the "end at"
//! override for quick runs, what is stored, a scrubber over the stored
//! frames with play/pause, and the lens-pose plots (decentration in mm,
//! tilt in degrees and the study's eq. 4 proxy Δx in mm against time,
//! rotation phases shaded, a vertical cursor at the current frame; clicking
//! or dragging in a plot moves the cursor).

use super::SimCommand;
use super::phases::Phase;
use super::pose::eq4_proxy_dx_mm;
use super::run::{RunEnd, RunProgress, SimRun};
use crate::command::Command;
use egui::{Color32, RichText};
use overshoot_core::fsi::output::LensPose;

/// Playback speeds offered (simulated seconds per wall-clock second).
const SPEEDS: [f64; 5] = [0.005, 0.01, 0.02, 0.05, 0.1];

/// What the panel shows this frame.
pub struct TimelineView<'a> {
    pub run: Option<&'a SimRun>,
    pub cursor: usize,
    pub playing: bool,
    pub progress: Option<RunProgress>,
    pub cancelling: bool,
    /// The stored run is of an earlier scene or mesh.
    pub stale: bool,
    /// A current mesh exists to run on.
    pub can_run: bool,
}

/// Panel-local state: the end-time override being typed and the speed.
pub struct TimelinePanel {
    end_text: String,
    /// Simulated seconds per wall-clock second while playing.
    pub speed: f64,
    /// Run the reduced-order model (`fsi::reduced`) instead of the full
    /// solver: a preview, several times faster on linear scenes.
    pub reduced_preview: bool,
}

/// Krylov states per sequence of the GUI's reduced preview (24: the
/// measured 0.5 % / 0.2 % / 0.8 % on the porcine coarse run).
pub const REDUCED_PREVIEW_STATES: usize = 24;

impl Default for TimelinePanel {
    fn default() -> Self {
        Self {
            end_text: String::new(),
            speed: 0.01,
            reduced_preview: false,
        }
    }
}

impl TimelinePanel {
    /// The typed end time: `Ok(None)` when empty (the scene's full span).
    pub fn end_override_s(&self) -> Result<Option<f64>, String> {
        let text = self.end_text.trim().trim_end_matches('s').trim();
        if text.is_empty() {
            return Ok(None);
        }
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(Some(v)),
            _ => Err(format!(
                "simulated time \"{}\": expected a positive number of seconds, e.g. 0.1",
                self.end_text.trim()
            )),
        }
    }

    /// Set the "end at" field (tests and scripts).
    pub fn set_end_text(&mut self, text: &str) {
        self.end_text = text.to_string();
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, view: TimelineView, commands: &mut Vec<Command>) {
        let push =
            |commands: &mut Vec<Command>, c: SimCommand| commands.push(Command::Simulation(c));
        ui.add_space(4.0);
        ui.horizontal(|ui| {
            self.run_controls(ui, &view, commands);
            if let Some(run) = view.run {
                ui.separator();
                run_summary(ui, run, view.stale);
            }
        });
        let Some(run) = view.run.filter(|r| !r.frames.is_empty()) else {
            ui.label(
                RichText::new("No simulation yet: Simulation > Run (Ctrl+R). Set \"end at\" (e.g. 0.1 s) for a quick run.")
                    .weak(),
            );
            return;
        };
        let last = run.frames.len() - 1;
        let cursor = view.cursor.min(last);
        let frame = &run.frames[cursor];
        ui.horizontal(|ui| {
            if ui
                .button("|<")
                .on_hover_text("first frame (Home)")
                .clicked()
            {
                push(commands, SimCommand::Seek(0));
            }
            if ui
                .button("<")
                .on_hover_text("previous frame (Left arrow)")
                .clicked()
            {
                push(commands, SimCommand::Step(-1));
            }
            let (icon, tip) = if view.playing {
                ("Pause", "pause (Space)")
            } else {
                ("Play", "play (Space)")
            };
            if ui.button(icon).on_hover_text(tip).clicked() {
                push(commands, SimCommand::SetPlaying(!view.playing));
            }
            if ui
                .button(">")
                .on_hover_text("next frame (Right arrow)")
                .clicked()
            {
                push(commands, SimCommand::Step(1));
            }
            if ui.button(">|").on_hover_text("last frame (End)").clicked() {
                push(commands, SimCommand::Seek(last));
            }
            egui::ComboBox::from_id_salt("play_speed")
                .width(70.0)
                .selected_text(format!("{}×", self.speed))
                .show_ui(ui, |ui| {
                    for s in SPEEDS {
                        ui.selectable_value(&mut self.speed, s, format!("{s}×"));
                    }
                })
                .response
                .on_hover_text("playback speed: simulated seconds per second");
            ui.label(
                RichText::new(format!(
                    "t = {:.2} ms · frame {}/{}",
                    frame.t_s * 1e3,
                    cursor + 1,
                    run.frames.len()
                ))
                .monospace(),
            );
            let mut index = cursor;
            ui.spacing_mut().slider_width = (ui.available_width() - 16.0).max(80.0);
            let slider = ui.add(
                egui::Slider::new(&mut index, 0..=last)
                    .show_value(false)
                    .text(""),
            );
            if slider.changed() {
                push(commands, SimCommand::Seek(index));
            }
        });
        pose_plots(ui, run, frame.t_s, commands);
    }

    fn run_controls(
        &mut self,
        ui: &mut egui::Ui,
        view: &TimelineView,
        commands: &mut Vec<Command>,
    ) {
        if let Some(p) = &view.progress {
            if view.cancelling {
                ui.add_enabled(false, egui::Button::new("Cancel"));
            } else if ui
                .button("Cancel run")
                .on_hover_text("stop after the current step (Esc); the frames so far are kept")
                .clicked()
            {
                commands.push(Command::Simulation(SimCommand::Cancel));
            }
            ui.add(
                egui::ProgressBar::new(p.fraction as f32)
                    .desired_width(160.0)
                    .show_percentage(),
            );
            let state = if view.cancelling {
                "cancelling…"
            } else {
                p.stage.as_str()
            };
            ui.label(format!(
                "t = {:.4} s of {:.4} s · {state} ({:.0} s)",
                p.t_s, p.end_s, p.elapsed_s
            ));
        } else if ui
            .add_enabled(view.can_run, egui::Button::new("Run simulation"))
            .on_hover_text("run the FSI solver on the current scene and mesh (Ctrl+R)")
            .on_disabled_hover_text("needs the mesh of the current scene")
            .clicked()
        {
            commands.push(Command::Simulation(SimCommand::Run));
        }
        ui.label("end at");
        let error = self.end_override_s().err();
        let mut edit = egui::TextEdit::singleline(&mut self.end_text)
            .desired_width(56.0)
            .hint_text("full");
        if error.is_some() {
            edit = edit.text_color(Color32::from_rgb(200, 30, 30));
        }
        ui.add(edit).on_hover_text(
            "simulated time to stop at, in s (e.g. 0.1 for a quick run); empty = the scene's rotation + settling",
        );
        ui.label("s");
        ui.checkbox(&mut self.reduced_preview, "reduced preview")
            .on_hover_text(format!(
                "run a reduced-order model ({REDUCED_PREVIEW_STATES} Krylov states per sequence) of the same scene instead of the full solver: on the porcine coarse mesh ≈ 2 s instead of ≈ 24 s (two cores), lens pose within ≈ 0.5–1 % of the full run (BENCHMARKS.md); linear scenes only (convection and geometric nonlinearity off), fluid pressure not reconstructed"
            ));
        if let Some(error) = error {
            ui.label(
                RichText::new(error)
                    .color(Color32::from_rgb(200, 30, 30))
                    .small(),
            );
        }
    }
}

/// What the stored run is: its state, size and decimation.
fn run_summary(ui: &mut egui::Ui, run: &SimRun, stale: bool) {
    if stale {
        ui.label(
            RichText::new("stale: the scene or mesh changed since this run — Run again")
                .color(Color32::from_rgb(190, 110, 0))
                .strong(),
        );
    }
    match &run.end {
        RunEnd::Complete => {}
        RunEnd::Cancelled { t_s } => {
            ui.label(
                RichText::new(format!("cancelled at {t_s:.4} s"))
                    .color(Color32::from_rgb(190, 110, 0)),
            );
        }
        RunEnd::Failed { message } => {
            ui.label(
                RichText::new(format!("stopped: {message}")).color(Color32::from_rgb(200, 30, 30)),
            );
        }
    }
    let every = if run.stride == 1 {
        "every output".to_string()
    } else {
        format!("every {}th output", run.stride)
    };
    ui.label(format!(
        "{} frames stored ({every} of {}, {:.0} MB of {:.0} MB) · {} unknowns · {:.1} s wall",
        run.frames.len(),
        run.outputs,
        run.stored_bytes as f64 / 1048576.0,
        run.budget_bytes as f64 / 1048576.0,
        run.unknowns,
        run.wall_s,
    ));
    if let Some(dim) = run.reduced_dimension {
        ui.label(
            RichText::new(format!(
                "reduced-order preview: {dim} dimensions (fluid pressure not reconstructed)"
            ))
            .color(Color32::from_rgb(190, 110, 0)),
        );
    }
}

fn phase_fill(phase: Phase) -> Option<Color32> {
    match phase {
        Phase::Acceleration => Some(Color32::from_rgba_unmultiplied(255, 170, 60, 40)),
        Phase::Cruise => Some(Color32::from_rgba_unmultiplied(120, 200, 120, 40)),
        Phase::Deceleration => Some(Color32::from_rgba_unmultiplied(90, 150, 240, 40)),
        Phase::AtRest => None,
    }
}

/// Decentration, tilt and the eq. 4 proxy side by side, sharing the time
/// axis (each a [`crate::trace_plot::TracePlot`]).
fn pose_plots(ui: &mut egui::Ui, run: &SimRun, cursor_t_s: f64, commands: &mut Vec<Command>) {
    use crate::trace_plot::{Series, Shade, TracePlot};
    let gaps = 2.0 * ui.spacing().item_spacing.x;
    let width = ((ui.available_width() - gaps) / 3.0).max(120.0);
    let t_s: Vec<f64> = run.lens_pose.iter().map(|p| p.t_s).collect();
    let series = |f: fn(&LensPose) -> f64| -> Vec<f64> { run.lens_pose.iter().map(f).collect() };
    let shades: Vec<Shade> = run
        .phases
        .iter()
        .filter_map(|span| {
            phase_fill(span.phase).map(|color| Shade {
                label: span.phase.label().to_string(),
                from_s: span.start_s,
                to_s: span.end_s,
                color,
            })
        })
        .collect();
    let plots = [
        (
            "pose_dec",
            "decentration (mm)",
            series(|p| p.dec_mm),
            Color32::from_rgb(200, 60, 40),
            "decentration of the anterior lens vertex D perpendicular to the optical axis (solver sign: along the axis turned +90°)",
        ),
        (
            "pose_tilt",
            "tilt (deg)",
            series(|p| p.tilt_deg),
            Color32::from_rgb(40, 90, 200),
            "lens tilt about D, counter-clockwise",
        ),
        (
            "pose_eq4",
            "eq. 4 Δx P4−P1 (mm)",
            series(|p| eq4_proxy_dx_mm(p.tilt_deg, p.dec_mm)),
            Color32::from_rgb(30, 140, 90),
            "the study's eq. 4 proxy −0.000112 + 0.01977·tilt − 1.097·dec (as overshoot-cli simulate writes it)",
        ),
    ];
    crate::trace_plot::shade_key(ui, &shades);
    let height = (ui.available_height() - 4.0).max(90.0);
    ui.horizontal(|ui| {
        for (id, label, values, color, tip) in plots {
            ui.allocate_ui(egui::vec2(width, height), |ui| {
                ui.set_width(width);
                let r = TracePlot::new(id)
                    .height(height)
                    .y_label(label, 1.0)
                    .include_x(0.0)
                    .include_x(run.planned_end_s())
                    .include_zero(true)
                    .interactive(false)
                    .legend(false)
                    .link("pose_time")
                    .shades(&shades)
                    .cursor(Some(cursor_t_s))
                    .series(Series::new(label, &t_s, &values).color(color).width(1.8))
                    .show(ui);
                if let Some(t) = r.picked_s {
                    commands.push(Command::Simulation(SimCommand::SeekTime(t)));
                }
            })
            .response
            .on_hover_text(tip);
        }
    });
}
