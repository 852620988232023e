//! The bottom status bar: mesh statistics, remesh progress with a Cancel
//! button, the scene file, and the last message (errors stay until dismissed).

use crate::command::Command;
use crate::mesh_source::MeshSummary;
use crate::worker::JobProgress;
use egui::{Color32, RichText};
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MessageLevel {
    Info,
    Error,
}

/// A one-line message for the user.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub level: MessageLevel,
    pub text: String,
}

impl Message {
    pub fn info(text: impl Into<String>) -> Self {
        Self {
            level: MessageLevel::Info,
            text: text.into(),
        }
    }

    pub fn error(text: impl Into<String>) -> Self {
        Self {
            level: MessageLevel::Error,
            text: text.into(),
        }
    }
}

/// What the status bar shows this frame.
pub struct StatusInfo<'a> {
    /// The mesh statistics and, unless hidden, how long meshing took (s).
    pub mesh: Option<(&'a MeshSummary, Option<f64>)>,
    pub remeshing: Option<JobProgress>,
    pub cancelling: bool,
    pub scene_path: Option<&'a Path>,
    pub dirty: bool,
}

/// The status bar panel.
#[derive(Default)]
pub struct StatusBar {
    pub message: Option<Message>,
}

impl StatusBar {
    pub fn ui(&mut self, ui: &mut egui::Ui, info: StatusInfo, commands: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            match info.mesh {
                Some((s, seconds)) => {
                    let time = seconds
                        .map(|t| format!(" · meshed in {t:.2} s"))
                        .unwrap_or_default();
                    ui.label(format!(
                        "{} elements · {} nodes · quality min {:.3} mean {:.3} · {} regions{time}",
                        s.elements,
                        s.nodes,
                        s.quality_min,
                        s.quality_mean,
                        s.regions.len(),
                    ))
                    .on_hover_text(
                        s.regions
                            .iter()
                            .map(|(name, n)| format!("{name}: {n} elements"))
                            .collect::<Vec<_>>()
                            .join("\n"),
                    );
                }
                None => {
                    ui.label("no mesh");
                }
            }
            if let Some(p) = &info.remeshing {
                ui.separator();
                // Cancel first: its place does not move while the texts after it change width.
                if info.cancelling {
                    ui.add_enabled(false, egui::Button::new("Cancel"));
                } else if ui
                    .button("Cancel")
                    .on_hover_text("stop remeshing; the last mesh stays")
                    .clicked()
                {
                    commands.push(Command::CancelRemesh);
                }
                ui.add(
                    egui::ProgressBar::new(p.fraction as f32)
                        .desired_width(160.0)
                        .show_percentage(),
                );
                let state = if info.cancelling {
                    "cancelling…"
                } else {
                    &p.stage
                };
                ui.label(format!("{state} ({:.1} s)", p.elapsed_secs));
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let file = match info.scene_path {
                    Some(p) => p.display().to_string(),
                    None => "built-in scene (not saved)".to_string(),
                };
                let dirty = if info.dirty { " (modified)" } else { "" };
                ui.label(RichText::new(format!("{file}{dirty}")).weak());
                if let Some(message) = &self.message {
                    ui.separator();
                    if message.level == MessageLevel::Error
                        && ui
                            .small_button("Dismiss")
                            .on_hover_text("hide this message")
                            .clicked()
                    {
                        commands.push(Command::DismissMessage);
                    }
                    let color = match message.level {
                        MessageLevel::Info => ui.visuals().text_color(),
                        MessageLevel::Error => Color32::from_rgb(200, 30, 30),
                    };
                    ui.add(egui::Label::new(RichText::new(&message.text).color(color)).truncate())
                        .on_hover_text(&message.text);
                }
            });
        });
    }
}
