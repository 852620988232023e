//! The left panel: the scene's geometry, materials, humors and mesh
//! settings, one row per field (label, value, unit).
//!
//! A value is committed when the field loses focus (Enter, Tab or a click
//! elsewhere); Escape restores the current value. A refused value stays in
//! the box, in red, with the reason under it, and the scene is unchanged
//! until a valid value is typed.

use crate::command::Command;
use crate::scene_fields::{self, FieldGroup, FieldKind, FieldSpec};
use egui::{Color32, RichText};
use overshoot_core::scene::Scene;
use std::collections::HashMap;

/// Text being edited in one field, and why it was refused (if it was).
#[derive(Clone, Debug, Default)]
struct FieldEdit {
    text: String,
    error: Option<String>,
}

/// The scene editor panel.
pub struct SceneEditor {
    groups: Vec<FieldGroup>,
    edits: HashMap<&'static str, FieldEdit>,
}

impl Default for SceneEditor {
    fn default() -> Self {
        Self {
            groups: scene_fields::field_groups(),
            edits: HashMap::new(),
        }
    }
}

/// Colour of refused values and their messages.
pub const ERROR_COLOR: Color32 = Color32::from_rgb(200, 30, 30);

impl SceneEditor {
    /// Forget every pending edit and message (after another scene was opened).
    pub fn reset(&mut self) {
        self.edits.clear();
    }

    /// The message shown next to field `key`, if its last value was refused.
    pub fn error(&self, key: &str) -> Option<&str> {
        self.edits.get(key).and_then(|e| e.error.as_deref())
    }

    /// Whether any field holds a refused value.
    pub fn has_errors(&self) -> bool {
        self.edits.values().any(|e| e.error.is_some())
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &Scene, commands: &mut Vec<Command>) {
        ui.add_space(4.0);
        ui.heading("Scene");
        ui.label(RichText::new(&scene.name).strong());
        if !scene.description.is_empty() {
            ui.label(RichText::new(&scene.description).small().weak());
        }
        ui.add_space(2.0);
        ui.label(
            RichText::new("Type a value and press Enter. A bare number keeps the unit shown; \"12000 kPa\" changes it.")
                .small()
                .weak(),
        );
        ui.separator();
        egui::ScrollArea::vertical()
            .auto_shrink([false, false])
            .show(ui, |ui| {
                for group in &self.groups {
                    egui::CollapsingHeader::new(group.title)
                        .default_open(true)
                        .show(ui, |ui| {
                            for field in &group.fields {
                                field_row(ui, field, scene, &mut self.edits, commands);
                            }
                        });
                }
            });
    }
}

fn field_row(
    ui: &mut egui::Ui,
    field: &FieldSpec,
    scene: &Scene,
    edits: &mut HashMap<&'static str, FieldEdit>,
    commands: &mut Vec<Command>,
) {
    let current = field.display_text(scene);
    ui.horizontal(|ui| field_widgets(ui, field, scene, &current, edits, commands));
    if let Some(error) = edits.get(field.key).and_then(|e| e.error.as_ref()) {
        ui.add(
            egui::Label::new(RichText::new(error).color(ERROR_COLOR).small())
                .wrap_mode(egui::TextWrapMode::Wrap),
        );
        ui.add_space(2.0);
    }
}

/// Width of the label column, in points.
const LABEL_WIDTH: f32 = 176.0;

fn field_widgets(
    ui: &mut egui::Ui,
    field: &FieldSpec,
    scene: &Scene,
    current: &str,
    edits: &mut HashMap<&'static str, FieldEdit>,
    commands: &mut Vec<Command>,
) {
    let current = current.to_string();
    let label = ui
        .allocate_ui_with_layout(
            egui::vec2(LABEL_WIDTH, ui.spacing().interact_size.y),
            egui::Layout::left_to_right(egui::Align::Center),
            |ui| {
                ui.set_min_width(LABEL_WIDTH);
                ui.label(field.label).on_hover_text(field.help)
            },
        )
        .inner;
    let edit = edits.entry(field.key).or_insert_with(|| FieldEdit {
        text: current.clone(),
        error: None,
    });
    let mut commit: Option<String> = None;
    match field.kind {
        FieldKind::Flag { get, .. } => {
            let mut value = get(scene);
            let response = ui.checkbox(&mut value, "").labelled_by(label.id);
            if response.changed() {
                commit = Some(value.to_string());
            }
        }
        FieldKind::Choice { options, get, .. } => {
            let selected = get(scene);
            ui.horizontal(|ui| {
                for option in options {
                    let response = ui
                        .selectable_label(selected == *option, *option)
                        .on_hover_text(field.help);
                    if response.clicked() && selected != *option {
                        commit = Some(option.to_string());
                    }
                }
            });
        }
        FieldKind::Quantity { .. } | FieldKind::Number { .. } => {
            let units_help = match field.kind {
                FieldKind::Quantity { accepted_units, .. } => {
                    format!("{}\nunits: {}", field.help, accepted_units())
                }
                _ => format!("{}\n(dimensionless)", field.help),
            };
            let mut text_edit = egui::TextEdit::singleline(&mut edit.text)
                .desired_width(84.0)
                .id_salt(field.key);
            if edit.error.is_some() {
                text_edit = text_edit.text_color(ERROR_COLOR);
            }
            let response = ui
                .add(text_edit)
                .labelled_by(label.id)
                .on_hover_text(units_help);
            if !response.has_focus() && !response.lost_focus() && edit.error.is_none() {
                // Not being edited: follow the scene (e.g. after opening a file).
                edit.text.clone_from(&current);
            }
            if response.lost_focus() {
                if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                    edit.text.clone_from(&current);
                    edit.error = None;
                } else if edit.text.trim() != current || edit.error.is_some() {
                    commit = Some(edit.text.clone());
                }
            }
            let unit = field.unit(scene);
            ui.label(if unit.is_empty() { "–" } else { unit });
        }
    }
    if let Some(text) = commit {
        match scene_fields::apply_edit(scene, field, &text) {
            Ok(candidate) => {
                edit.error = None;
                let unit = field.unit(&candidate);
                let shown = field.display_text(&candidate);
                edit.text.clone_from(&shown);
                commands.push(Command::SetScene {
                    scene: Box::new(candidate),
                    change: format!("{} = {shown} {unit}", field.label)
                        .trim_end()
                        .to_string(),
                });
            }
            Err(message) => edit.error = Some(message),
        }
    }
}
