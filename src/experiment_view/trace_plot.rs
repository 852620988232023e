//! The analysed trace Δx_P4−P1(t) in an egui_plot, time in ms from the end of
//! the rotation (or from frame 0 when it could not be found), with the
//! features marked: baseline, Y_peak at t_peak, the half- and quarter-depth
//! widths (t½, t¼) as bars between their crossings, the settling time; the
//! rejected frames as red crosses below the trace; and a cursor at the frame
//! the player shows. Clicking in the plot moves the player to that frame.
//! Drawn with the app's one trace plot (`crate::trace_plot`), the
//! features as its overlay.
//! Under it, the per-frame confidence strip ([`super::confidence_strip`]) on
//! the same time axis.

use super::analysis::AnalysisResult;
use super::confidence_strip::{self, TIME_AXIS_GROUP};
use crate::numbers;
use crate::optics_view::colors::{CLUTTER, image_color};
use crate::trace_plot::{Series, TracePlot};
use egui::Color32;
use egui_plot::{HLine, Line, LineStyle, MarkerShape, PlotPoints, Points, VLine};
use overshoot_core::optics::PurkinjeImage;

/// Width of the value axes, so the trace and the strip line up.
const Y_AXIS_WIDTH: f32 = 56.0;
/// Height of the confidence strip and its gap, points.
const STRIP_HEIGHT: f32 = 64.0;

/// Draw `result` (trace and confidence strip in `height`); returns the frame
/// index the user clicked, if any.
pub fn show(
    ui: &mut egui::Ui,
    result: &AnalysisResult,
    current_frame: usize,
    height: f32,
) -> Option<usize> {
    let t0 = result.t_stop_s.unwrap_or(0.0);
    let ms = |t_s: f64| (t_s - t0) * 1e3;
    let finite: Vec<f64> = result
        .dx_mm
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let lo = finite.iter().copied().fold(f64::MAX, f64::min);
    let hi = finite.iter().copied().fold(f64::MIN, f64::max);
    let reject_y = if finite.is_empty() {
        0.0
    } else {
        lo - 0.08 * (hi - lo).max(0.01)
    };
    let x_label = if result.t_stop_s.is_some() {
        "t − t_stop (ms)"
    } else {
        "t from frame 0 (ms)"
    };
    let trace = overshoot_core::signal::Trace {
        t_s: result.t_s.iter().map(|t| t - t0).collect(),
        value_mm: result.dx_mm.clone(),
    };
    let current = result
        .detections
        .iter()
        .position(|d| d.index == current_frame)
        .map(|i| result.t_s[i] - t0);
    let response = TracePlot::new("trace_plot")
        .height((height - STRIP_HEIGHT).max(80.0))
        .link(TIME_AXIS_GROUP)
        .y_axis_width(Y_AXIS_WIDTH)
        .x_label(x_label)
        .y_label("Δx P4−P1 (mm)", 1.0)
        .series(
            Series::trace("Δx(t)", &trace)
                .color(image_color(PurkinjeImage::P4))
                .width(1.5),
        )
        .overlay(|plot| {
            let rejected: PlotPoints = result
                .detections
                .iter()
                .zip(&result.t_s)
                .filter(|(d, _)| d.rejection.is_some())
                .map(|(_, &t)| [ms(t), reject_y])
                .collect();
            plot.points(
                Points::new("rejected frames", rejected)
                    .shape(MarkerShape::Cross)
                    .radius(3.0)
                    .color(CLUTTER),
            );
            if let Ok(f) = &result.features {
                features(plot, f);
            }
            if let Some(t) = current {
                plot.vline(
                    VLine::new("current frame", t * 1e3)
                        .color(Color32::from_gray(200))
                        .style(LineStyle::dashed_dense()),
                );
            }
        })
        .show(ui);
    confidence_strip::show(ui, result, t0, Y_AXIS_WIDTH);
    if let Some(picked_s) = response.picked_s {
        let t = picked_s + t0;
        return result
            .t_s
            .iter()
            .zip(&result.detections)
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .map(|(_, d)| d.index);
    }
    None
}

fn features(plot: &mut egui_plot::PlotUi<'_>, f: &overshoot_core::signal::Features) {
    let gold = Color32::from_rgb(255, 210, 90);
    let b = f.baseline_mm;
    // An HLine: a line through the plot's own bounds would widen them each frame.
    plot.hline(
        HLine::new("baseline", b)
            .color(Color32::from_gray(140))
            .style(LineStyle::dashed_loose()),
    );
    let peak_ms = f.t_peak_s * 1e3;
    plot.points(
        Points::new(
            format!(
                "Y_peak = {} at {}",
                numbers::with_unit(numbers::signed(f.y_peak_mm, 4), "mm"),
                numbers::with_unit(numbers::fixed(peak_ms, 1), "ms")
            ),
            vec![[peak_ms, b + f.y_peak_mm]],
        )
        .shape(MarkerShape::Diamond)
        .radius(6.0)
        .color(gold),
    );
    let widths = [
        (
            f.half_crossings_s,
            f.t_half_s,
            0.5,
            "t½",
            Color32::from_rgb(255, 140, 60),
        ),
        (
            f.quarter_crossings_s,
            f.t_quarter_s,
            0.25,
            "t¼",
            Color32::from_rgb(220, 90, 200),
        ),
    ];
    for (crossings, width, frac, name, color) in widths {
        if let (Some((a, c)), Some(w)) = (crossings, width) {
            let y = b + frac * f.y_peak_mm;
            plot.line(
                Line::new(
                    format!(
                        "{name} = {}",
                        numbers::with_unit(numbers::fixed(w * 1e3, 2), "ms")
                    ),
                    vec![[a * 1e3, y], [c * 1e3, y]],
                )
                .color(color)
                .width(2.5),
            );
        }
    }
    if let Some(s) = f.settling_time_s {
        plot.vline(
            VLine::new(
                format!(
                    "settled at {}",
                    numbers::with_unit(numbers::fixed(s * 1e3, 1), "ms")
                ),
                s * 1e3,
            )
            .color(Color32::from_rgb(120, 220, 120))
            .style(LineStyle::dashed_loose()),
        );
    }
}
