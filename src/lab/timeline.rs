//! The lab's one time axis: the recorded Δx_P4−P1 with its ±σ band and the
//! simulated Δx; the P1 (globe) track of both; the residual; the
//! detector's confidence strip. All on the stop axis, the phases of the
//! run shaded (`diagnosis::phases`: acceleration … settled), the cursor
//! drawn in each; a click or drag in any of them moves the cursor.

use super::recorded::{Recorded, relative_to_settled, residual};
use super::simulated::SimTraces;
use crate::experiment_view::confidence_strip::confidence_color;
use crate::optics_view::colors::CLUTTER;
use crate::trace_plot::{Series, SeriesStyle, Shade, TracePlot};
use egui::Color32;
use egui_plot::{Bar, BarChart, Plot};
use overshoot_core::diagnosis::phases::{Phase, phases};
use overshoot_core::fsi::from_scene::trapezoid_profile;
use overshoot_core::plot_svg::{SvgPanel, SvgSeries, SvgShade, panels_svg};
use overshoot_core::scene::Scene;
use overshoot_core::signal::Trace;

/// The time-axis group of the lab's plots.
pub const LAB_TIME_AXIS: &str = "lab_time_axis";

pub const RECORDED_COLOR: Color32 = Color32::from_rgb(40, 110, 220);
pub const SIMULATED_COLOR: Color32 = Color32::from_rgb(230, 120, 20);
pub const FITTED_COLOR: Color32 = Color32::from_rgb(40, 160, 80);

fn phase_color(p: Phase) -> Color32 {
    let (r, g, b) = match p {
        Phase::Acceleration => (255, 170, 60),
        Phase::Cruise => (120, 200, 120),
        Phase::Deceleration => (90, 150, 240),
        Phase::Overshoot => (230, 90, 90),
        Phase::Ringing => (200, 120, 220),
        Phase::Settled => (160, 160, 160),
    };
    Color32::from_rgba_unmultiplied(r, g, b, 36)
}

/// The phases of `scene`'s run on the stop axis, from the simulated trace
/// (the overshoot and ringing phases follow the model's trace).
pub fn phase_shades(scene: &Scene, sim: &SimTraces) -> Vec<Shade> {
    let Some(commanded) = trapezoid_profile(&scene.rotation) else {
        return Vec::new();
    };
    let (tau, dx): (Vec<f64>, Vec<f64>) = sim
        .dx
        .t_s
        .iter()
        .zip(&sim.dx.value_mm)
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .map(|(t, v)| (*t, *v))
        .unzip();
    if tau.len() < 4 {
        return Vec::new();
    }
    phases(&commanded, commanded.end_s(), &tau, &dx)
        .into_iter()
        .map(|p| Shade {
            label: p.phase.name().to_string(),
            from_s: p.from_s,
            to_s: p.to_s,
            color: phase_color(p.phase),
        })
        .collect()
}

/// What the timeline shows.
pub struct TimelineData<'a> {
    pub recorded: Option<&'a Recorded>,
    pub sim: Option<&'a SimTraces>,
    /// A fitted trace over the recording (stop axis, mm).
    pub fitted: Option<&'a Trace>,
    pub shades: &'a [Shade],
    pub cursor_s: f64,
}

/// The traces the panels derive from the data (owned, so that the
/// panels' series can borrow them): the P1 tracks relative to their settled
/// value, the residual and its zero line.
pub struct Derived {
    rec_p1: Option<Trace>,
    sim_p1: Option<Trace>,
    residual: Option<Trace>,
    zeros: Vec<f64>,
}

impl Derived {
    pub fn of(data: &TimelineData<'_>) -> Self {
        Self {
            rec_p1: data.recorded.map(|r| relative_to_settled(&r.p1_x)),
            sim_p1: data.sim.map(|s| relative_to_settled(&s.p1_x)),
            residual: match (data.recorded, data.sim) {
                (Some(r), Some(s)) => Some(residual(&r.dx, &s.dx, r.fps)),
                _ => None,
            },
            zeros: data.recorded.map_or(Vec::new(), |r| vec![0.0; r.len()]),
        }
    }
}

/// One panel of the time axis: what the app draws and the SVG export
/// writes (one list, so the two cannot differ).
pub struct Panel<'a> {
    pub id: &'static str,
    pub y_label: &'static str,
    /// Data unit (mm) to the unit shown.
    pub y_scale: f64,
    pub legend: bool,
    pub series: Vec<Series<'a>>,
}

/// The three panels: Δx (recorded ± σ, simulated, fitted), the P1 track,
/// the residual.
pub fn panels<'a>(data: &TimelineData<'a>, derived: &'a Derived) -> Vec<Panel<'a>> {
    let mut dx_series = Vec::new();
    if let Some(r) = data.recorded {
        dx_series.push(
            Series::trace("recorded Δx", &r.dx)
                .band(&r.sigma_mm)
                .color(RECORDED_COLOR),
        );
    }
    if let Some(s) = data.sim {
        dx_series.push(Series::trace("simulated Δx", &s.dx).color(SIMULATED_COLOR));
    }
    if let Some(f) = data.fitted {
        dx_series.push(Series::trace("fitted Δx", f).color(FITTED_COLOR).dashed());
    }
    let mut p1_series = Vec::new();
    if let Some(t) = &derived.rec_p1 {
        p1_series.push(Series::trace("recorded P1", t).color(RECORDED_COLOR));
    }
    if let Some(t) = &derived.sim_p1 {
        p1_series.push(Series::trace("simulated P1", t).color(SIMULATED_COLOR));
    }
    let mut res_series = Vec::new();
    if let Some(t) = &derived.residual {
        let band = data.recorded.map(|r| r.sigma_mm.as_slice()).unwrap_or(&[]);
        res_series.push(
            Series::trace("recorded − simulated", t)
                .color(Color32::from_rgb(200, 40, 40))
                .band(band),
        );
        if let Some(r) = data.recorded {
            res_series.push(
                Series::new("0", &r.dx.t_s, &derived.zeros)
                    .color(Color32::from_gray(150))
                    .width(0.8),
            );
        }
    }
    vec![
        Panel {
            id: "lab_dx",
            y_label: "Δx P4−P1 (mm)",
            y_scale: 1.0,
            legend: true,
            series: dx_series,
        },
        Panel {
            id: "lab_p1",
            y_label: "P1 x − settled (mm)",
            y_scale: 1.0,
            legend: true,
            series: p1_series,
        },
        Panel {
            id: "lab_residual",
            y_label: "residual (µm)",
            y_scale: 1e3,
            legend: false,
            series: res_series,
        },
    ]
}

/// The time axis's panels as an SVG document (`overshoot_core::plot_svg`),
/// the phases shaded: the vector twin of "Save plots as PNG".
pub fn timeline_svg(data: &TimelineData<'_>) -> String {
    let derived = Derived::of(data);
    let panels: Vec<SvgPanel<'_>> = panels(data, &derived)
        .into_iter()
        .map(|p| SvgPanel {
            y_label: p.y_label.to_string(),
            y_scale: p.y_scale,
            series: p
                .series
                .into_iter()
                .map(|s| {
                    let [r, g, b, _] = s.color.to_srgba_unmultiplied();
                    SvgSeries {
                        label: s.name,
                        t_s: s.t_s,
                        value: s.value,
                        band: s.band,
                        rgb: [r, g, b],
                        dashed: matches!(s.style, SeriesStyle::Line { dashed: true, .. }),
                    }
                })
                .collect(),
        })
        .collect();
    let shades: Vec<SvgShade> = data
        .shades
        .iter()
        .map(|s| {
            let [r, g, b, a] = s.color.to_srgba_unmultiplied();
            SvgShade {
                label: s.label.clone(),
                from_s: s.from_s,
                to_s: s.to_s,
                rgb: [r, g, b],
                opacity: f64::from(a) / 255.0,
            }
        })
        .collect();
    panels_svg("t − t_stop (ms)", &panels, &shades)
}

/// Draw the plots in `height`; returns the time picked by the user.
pub fn plots_ui(ui: &mut egui::Ui, data: &TimelineData<'_>, height: f32) -> Option<f64> {
    let mut picked = None;
    if !data.shades.is_empty() {
        crate::trace_plot::shade_key(ui, data.shades);
    }
    let main_h = (height * 0.42).max(90.0);
    let side_h = (height * 0.22).max(60.0);
    let strip_h = (height - main_h - 2.0 * side_h - 24.0).max(36.0);
    let derived = Derived::of(data);
    for (k, panel) in panels(data, &derived).into_iter().enumerate() {
        let first = k == 0;
        let r = TracePlot::new(panel.id)
            .height(if first { main_h } else { side_h })
            .y_label(panel.y_label, panel.y_scale)
            .x_label(if first { "t − t_stop (ms)" } else { "" })
            .link(LAB_TIME_AXIS)
            .shades(data.shades)
            .cursor(Some(data.cursor_s))
            .legend(panel.legend)
            .all_series(panel.series)
            .show(ui);
        picked = picked.or(r.picked_s);
    }
    if let Some(rec) = data.recorded {
        confidence_strip(ui, rec, strip_h);
    }
    picked
}

fn confidence_strip(ui: &mut egui::Ui, rec: &Recorded, height: f32) {
    let frame_ms = 1e3 / rec.fps.max(1e-9);
    let bars: Vec<Bar> = rec
        .dx
        .t_s
        .iter()
        .zip(&rec.confidence)
        .zip(&rec.dx.value_mm)
        .map(|((&t, &c), &v)| {
            if v.is_finite() {
                Bar::new(t * 1e3, c).fill(confidence_color(c))
            } else {
                Bar::new(t * 1e3, 1.0).fill(CLUTTER.gamma_multiply(0.35))
            }
            .width(frame_ms)
            .stroke(egui::Stroke::NONE)
        })
        .collect();
    Plot::new("lab_confidence")
        .height(height)
        .link_axis(egui::Id::unique(LAB_TIME_AXIS), [true, false])
        .link_cursor(egui::Id::unique(LAB_TIME_AXIS), [true, false])
        .default_y_bounds(0.0, 1.05)
        .allow_zoom([true, false])
        .allow_drag([true, false])
        .allow_scroll([true, false])
        .show_x(false)
        .y_axis_min_width(56.0)
        .y_axis_label("confidence")
        .show(ui, |plot| {
            plot.bar_chart(BarChart::new("confidence per frame", bars));
        });
}
