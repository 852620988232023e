//! The live parameters of the lab: a slider with typed entry and unit for
//! each scene value the fast model represents (zonular modulus and
//! pretension, the damping control points' values, the fast effect terms of
//! `model::effects::REGISTRY`), reached by dotted key (`scene::keys`).
//!
//! A moved slider or a typed value is set with `scene::keys::set_si`, which
//! validates the whole scene: a refused value keeps the scene and shows the
//! core's message under the slider. An accepted one becomes a
//! `Command::SetScene`, so the scene editor, Save and the fits all see it.

use overshoot_core::model::effects::REGISTRY;
use overshoot_core::model::fast::KeyRange;
use overshoot_core::scene::Scene;
use overshoot_core::scene::keys::{get_si, set_si};
use std::collections::BTreeMap;

/// One live parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveParam {
    pub key: String,
    pub label: String,
    /// Display unit and SI value of one display unit.
    pub unit: &'static str,
    pub unit_si: f64,
    /// Slider range, SI.
    pub lo_si: f64,
    pub hi_si: f64,
    pub log: bool,
    /// Hover help: what it is and where its range comes from.
    pub help: String,
}

/// Display unit of a key (unit, SI per unit).
fn display_unit(key: &str) -> (&'static str, f64) {
    if key.contains("youngs_modulus") || key.contains("pretension") {
        ("kPa", 1e3)
    } else if key.starts_with("damping.points") && key.ends_with(".value") {
        ("Pa·s", 1.0)
    } else if key.starts_with("damping.points") && key.ends_with(".time") {
        ("ms", 1e-3)
    } else if key.ends_with("frequency") {
        ("Hz", 1.0)
    } else if key == "effects.stage_overshoot" {
        ("°", std::f64::consts::PI / 180.0)
    } else {
        ("", 1.0)
    }
}

fn label_of(key: &str) -> String {
    match key {
        "zonules.youngs_modulus" => "Zonular modulus E".into(),
        "zonules.pretension" => "Zonular pretension".into(),
        "effects.stage_overshoot" => "Stage overshoot".into(),
        "effects.stage_overshoot_frequency" => "Stage ringing frequency".into(),
        "effects.stage_overshoot_damping_ratio" => "Stage damping ratio ζ".into(),
        "effects.globe_natural_frequency" => "Globe natural frequency".into(),
        "effects.globe_damping_ratio" => "Globe damping ratio ζ".into(),
        k => {
            if let Some(i) = k
                .strip_prefix("damping.points[")
                .and_then(|r| r.split_once(']'))
                .map(|(i, _)| i)
            {
                format!("Damping C(t) point {i}")
            } else {
                k.to_string()
            }
        }
    }
}

/// The live parameters of `scene` over the fast model's `ranges` (the box
/// it is or will be built for): every range's key, and every damping
/// control point (sliders over the damping range of the box).
pub fn live_params(scene: &Scene, ranges: &[KeyRange]) -> Vec<LiveParam> {
    let damping = ranges
        .iter()
        .find(|r| r.key.starts_with("damping.points["))
        .cloned();
    let mut keys: Vec<(String, Option<KeyRange>)> = Vec::new();
    let mut push = |key: String, range: Option<KeyRange>| {
        if !keys.iter().any(|(k, _)| *k == key) {
            keys.push((key, range));
        }
    };
    push("zonules.youngs_modulus".into(), None);
    push("zonules.pretension".into(), None);
    for i in 0..scene.damping.points.len() {
        push(format!("damping.points[{i}].value"), damping.clone());
    }
    for r in ranges {
        push(r.key.clone(), Some(r.clone()));
    }
    keys.into_iter()
        .filter_map(|(key, range)| {
            let range = ranges.iter().find(|r| r.key == key).cloned().or(range)?;
            let (unit, unit_si) = display_unit(&key);
            let term = REGISTRY
                .iter()
                .find(|t| t.params.iter().any(|p| p.key == key));
            let source = match term {
                Some(t) => format!("effect term `{}`: {}", t.name, t.summary),
                None => "the study's model".to_string(),
            };
            get_si(scene, &key).ok()?;
            Some(LiveParam {
                label: label_of(&key),
                help: format!(
                    "{key} in {}; slider range {} … {} {unit} = the fast model's box ({source}); type a value to go outside it (the fast model then refuses it)",
                    if unit.is_empty() { "1 (a ratio)" } else { unit },
                    fmt(range.lo_si / unit_si),
                    fmt(range.hi_si / unit_si),
                ),
                key,
                unit,
                unit_si,
                lo_si: range.lo_si,
                hi_si: range.hi_si,
                log: range.log,
            })
        })
        .collect()
}

fn fmt(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// The sliders; returns the accepted scene edits `(scene, change)`.
/// `errors` holds the core's message of a refused value per key.
pub fn sliders_ui(
    ui: &mut egui::Ui,
    scene: &Scene,
    params: &[LiveParam],
    errors: &mut BTreeMap<String, String>,
) -> Option<(Scene, String)> {
    let mut edit = None;
    egui::Grid::new("lab_live_params")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for p in params {
                let Ok(si) = get_si(scene, &p.key) else {
                    continue;
                };
                let label = ui.label(&p.label).on_hover_text(&p.help);
                let mut shown = si / p.unit_si;
                let (lo, hi) = (p.lo_si / p.unit_si, p.hi_si / p.unit_si);
                let slider = egui::Slider::new(&mut shown, lo..=hi)
                    .logarithmic(p.log && lo > 0.0)
                    .clamping(egui::SliderClamping::Never)
                    .suffix(if p.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {}", p.unit)
                    });
                let response = ui.add(slider).labelled_by(label.id).on_hover_text(&p.help);
                ui.end_row();
                if response.changed() && shown.to_bits() != (si / p.unit_si).to_bits() {
                    match set_si(scene, &p.key, shown * p.unit_si) {
                        Ok(s) => {
                            errors.remove(&p.key);
                            edit = Some((s, format!("{} = {} {}", p.key, fmt(shown), p.unit)));
                        }
                        Err(e) => {
                            errors.insert(p.key.clone(), e.to_string());
                        }
                    }
                }
                if let Some(e) = errors.get(&p.key) {
                    ui.label("");
                    ui.colored_label(ui.visuals().error_fg_color, e);
                    ui.end_row();
                }
            }
        });
    edit
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lab::fast_model::default_ranges;

    #[test]
    fn every_live_parameter_is_a_scene_value_with_a_range() {
        let scene = Scene::porcine_default();
        let params = live_params(&scene, &default_ranges(&scene));
        assert!(
            params
                .iter()
                .any(|p| p.key == "zonules.youngs_modulus" && p.unit == "kPa")
        );
        assert!(params.iter().any(|p| p.key == "damping.points[1].value"));
        assert!(
            params
                .iter()
                .any(|p| p.key == "effects.globe_damping_ratio")
        );
        for p in &params {
            assert!(p.lo_si < p.hi_si, "{p:?}");
            assert!(get_si(&scene, &p.key).is_ok());
        }
    }
}
