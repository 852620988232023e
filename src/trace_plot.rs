//! The one reusable plot of time traces: any number of [`Series`] (a
//! `signal::Trace` or plain time/value columns), each a line broken at
//! non-finite samples or a set of points, optionally with a ±σ band;
//! shaded time spans (phases) behind them; a cursor line; a time axis in
//! ms that other plots can share ([`TracePlot::link`]). A click (and, in a
//! plot that cannot pan, a drag) reports the time under the pointer, so any
//! plot of the app can drive a scrubber.
//!
//! Times come in seconds and are drawn in ms; values are multiplied by the
//! plot's `value_scale` (1 for mm, 1000 for µm) so the axis label carries
//! the unit.

use egui::Color32;
use egui_plot::{
    FilledArea, Legend, Line, LineStyle, MarkerShape, Plot, PlotPoints, Points, Span, VLine,
};
use overshoot_core::signal::Trace;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SeriesStyle {
    Line { width: f32, dashed: bool },
    Points { radius: f32 },
}

/// One series of a plot.
#[derive(Clone, Debug)]
pub struct Series<'a> {
    pub name: String,
    /// Sample times (s, on whatever axis the plot shows).
    pub t_s: &'a [f64],
    /// Values (the plot's data unit, e.g. mm); non-finite = gap.
    pub value: &'a [f64],
    /// ±1σ band per sample (same unit), drawn as a filled area.
    pub band: Option<&'a [f64]>,
    pub color: Color32,
    pub style: SeriesStyle,
}

impl<'a> Series<'a> {
    /// A line through `t_s`, `value`.
    pub fn new(name: impl Into<String>, t_s: &'a [f64], value: &'a [f64]) -> Self {
        Self {
            name: name.into(),
            t_s,
            value,
            band: None,
            color: Color32::from_rgb(60, 120, 220),
            style: SeriesStyle::Line {
                width: 1.6,
                dashed: false,
            },
        }
    }

    /// A line through a `signal::Trace`.
    pub fn trace(name: impl Into<String>, trace: &'a Trace) -> Self {
        Self::new(name, &trace.t_s, &trace.value_mm)
    }

    pub fn color(mut self, color: Color32) -> Self {
        self.color = color;
        self
    }

    /// A ±σ band (same length as the values; non-finite σ leaves a gap).
    pub fn band(mut self, sigma: &'a [f64]) -> Self {
        self.band = Some(sigma);
        self
    }

    pub fn dashed(mut self) -> Self {
        if let SeriesStyle::Line { dashed, .. } = &mut self.style {
            *dashed = true;
        }
        self
    }

    pub fn width(mut self, w: f32) -> Self {
        if let SeriesStyle::Line { width, .. } = &mut self.style {
            *width = w;
        }
        self
    }

    pub fn points(mut self, radius: f32) -> Self {
        self.style = SeriesStyle::Points { radius };
        self
    }
}

/// A shaded span of time (a phase).
#[derive(Clone, Debug, PartialEq)]
pub struct Shade {
    pub label: String,
    pub from_s: f64,
    pub to_s: f64,
    pub color: Color32,
}

/// What the user did in the plot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TracePlotResponse {
    /// Time (s) under the pointer when clicked or dragged.
    pub picked_s: Option<f64>,
    pub hovered: bool,
}

/// A plot of [`Series`] on a time axis in ms.
pub struct TracePlot<'a> {
    id: String,
    height: f32,
    x_label: String,
    y_label: String,
    value_scale: f64,
    series: Vec<Series<'a>>,
    shades: &'a [Shade],
    cursor_s: Option<f64>,
    link: Option<String>,
    y_axis_width: f32,
    legend: bool,
    include_zero: bool,
    include_x_s: Vec<f64>,
    interactive: bool,
    overlay: Option<Overlay<'a>>,
}

/// Extra items drawn over the series (feature marks, rejected frames).
pub type Overlay<'a> = Box<dyn FnOnce(&mut egui_plot::PlotUi<'_>) + 'a>;

impl<'a> TracePlot<'a> {
    pub fn new(id: impl Into<String>) -> Self {
        Self {
            id: id.into(),
            height: 160.0,
            x_label: "t (ms)".into(),
            y_label: String::new(),
            value_scale: 1.0,
            series: Vec::new(),
            shades: &[],
            cursor_s: None,
            link: None,
            y_axis_width: 56.0,
            legend: true,
            include_zero: false,
            include_x_s: Vec::new(),
            interactive: true,
            overlay: None,
        }
    }

    /// Always show this time (s) on the axis.
    pub fn include_x(mut self, t_s: f64) -> Self {
        self.include_x_s.push(t_s);
        self
    }

    /// `false`: no pan, zoom or scroll (plots that only pick a time).
    pub fn interactive(mut self, on: bool) -> Self {
        self.interactive = on;
        self
    }

    /// Draw `f` after the series (in plot units: ms and the scaled values).
    pub fn overlay(mut self, f: impl FnOnce(&mut egui_plot::PlotUi<'_>) + 'a) -> Self {
        self.overlay = Some(Box::new(f));
        self
    }

    pub fn height(mut self, h: f32) -> Self {
        self.height = h;
        self
    }

    pub fn x_label(mut self, label: impl Into<String>) -> Self {
        self.x_label = label.into();
        self
    }

    /// The value axis label (with its unit) and the factor from the data
    /// unit to it (1000 for mm → µm).
    pub fn y_label(mut self, label: impl Into<String>, value_scale: f64) -> Self {
        self.y_label = label.into();
        self.value_scale = value_scale;
        self
    }

    pub fn series(mut self, s: Series<'a>) -> Self {
        self.series.push(s);
        self
    }

    pub fn all_series(mut self, s: impl IntoIterator<Item = Series<'a>>) -> Self {
        self.series.extend(s);
        self
    }

    pub fn shades(mut self, shades: &'a [Shade]) -> Self {
        self.shades = shades;
        self
    }

    pub fn cursor(mut self, t_s: Option<f64>) -> Self {
        self.cursor_s = t_s;
        self
    }

    /// Share the time axis (and its cursor) with every plot of `group`.
    pub fn link(mut self, group: &str) -> Self {
        self.link = Some(group.to_string());
        self
    }

    pub fn y_axis_width(mut self, w: f32) -> Self {
        self.y_axis_width = w;
        self
    }

    pub fn legend(mut self, on: bool) -> Self {
        self.legend = on;
        self
    }

    pub fn include_zero(mut self, on: bool) -> Self {
        self.include_zero = on;
        self
    }

    pub fn show(self, ui: &mut egui::Ui) -> TracePlotResponse {
        let scale = self.value_scale;
        let mut plot = Plot::new(&self.id)
            .height(self.height)
            .x_axis_label(self.x_label.clone())
            .y_axis_label(self.y_label.clone())
            .y_axis_min_width(self.y_axis_width)
            .allow_double_click_reset(true);
        if self.legend {
            plot = plot.legend(Legend::default().position(egui_plot::Corner::RightTop));
        }
        if self.include_zero {
            plot = plot.include_y(0.0);
        }
        for t in &self.include_x_s {
            plot = plot.include_x(t * 1e3);
        }
        if !self.interactive {
            plot = plot
                .allow_drag(false)
                .allow_zoom(false)
                .allow_scroll(false)
                .allow_boxed_zoom(false)
                .allow_double_click_reset(false);
        }
        let overlay = self.overlay;
        let interactive = self.interactive;
        if let Some(group) = &self.link {
            plot = plot
                .link_axis(egui::Id::unique(group.as_str()), [true, false])
                .link_cursor(egui::Id::unique(group.as_str()), [true, false]);
        }
        let response = plot.show(ui, |p| {
            // Unnamed, so they stay out of the legend (a caller shows
            // their key, e.g. `shade_key`); a text item would feed the
            // plot's own bounds back into them.
            for shade in self.shades {
                if shade.to_s > shade.from_s {
                    p.span(Span::new("", shade.from_s * 1e3..=shade.to_s * 1e3).fill(shade.color));
                }
            }
            for s in &self.series {
                draw_series(p, s, scale);
            }
            if let Some(f) = overlay {
                f(p);
            }
            if let Some(t) = self.cursor_s.filter(|t| t.is_finite()) {
                p.vline(VLine::new("", t * 1e3).color(ui_cursor_color()).width(1.2));
            }
        });
        let r = &response.response;
        // a drag pans an interactive plot; it scrubs one that cannot pan
        let picked_s = (r.clicked() || (!interactive && r.dragged()))
            .then(|| r.interact_pointer_pos())
            .flatten()
            .map(|pos| response.transform.value_from_position(pos).x * 1e-3);
        TracePlotResponse {
            picked_s,
            hovered: r.hovered(),
        }
    }
}

/// A row naming each shade in its colour (the shades' key, outside the plot).
pub fn shade_key(ui: &mut egui::Ui, shades: &[Shade]) {
    ui.horizontal_wrapped(|ui| {
        let mut seen: Vec<&str> = Vec::new();
        for s in shades {
            if seen.contains(&s.label.as_str()) {
                continue;
            }
            seen.push(&s.label);
            let [r, g, b, _] = s.color.to_array();
            ui.label(
                egui::RichText::new(format!(" {} ", s.label))
                    .small()
                    .background_color(Color32::from_rgba_unmultiplied(r, g, b, 90)),
            );
        }
    });
}

fn ui_cursor_color() -> Color32 {
    Color32::from_gray(120)
}

/// Runs of consecutive finite samples, as index ranges.
pub fn finite_runs(t_s: &[f64], value: &[f64]) -> Vec<std::ops::Range<usize>> {
    let n = t_s.len().min(value.len());
    let mut runs = Vec::new();
    let mut start = None;
    for i in 0..=n {
        let ok = i < n && t_s[i].is_finite() && value[i].is_finite();
        match (ok, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    runs
}

fn draw_series(p: &mut egui_plot::PlotUi<'_>, s: &Series<'_>, scale: f64) {
    let runs = finite_runs(s.t_s, s.value);
    if let Some(sigma) = s.band {
        for run in &runs {
            let idx: Vec<usize> = run
                .clone()
                .filter(|&i| sigma.get(i).is_some_and(|v| v.is_finite()))
                .collect();
            if idx.len() < 2 {
                continue;
            }
            let xs: Vec<f64> = idx.iter().map(|&i| s.t_s[i] * 1e3).collect();
            let lo: Vec<f64> = idx
                .iter()
                .map(|&i| (s.value[i] - sigma[i]) * scale)
                .collect();
            let hi: Vec<f64> = idx
                .iter()
                .map(|&i| (s.value[i] + sigma[i]) * scale)
                .collect();
            p.add(
                FilledArea::new(format!("{} ±σ", s.name), &xs, &lo, &hi)
                    .fill_color(s.color.gamma_multiply(0.25)),
            );
        }
    }
    match s.style {
        SeriesStyle::Line { width, dashed } => {
            for run in runs {
                let points: PlotPoints =
                    run.map(|i| [s.t_s[i] * 1e3, s.value[i] * scale]).collect();
                let mut line = Line::new(s.name.clone(), points)
                    .color(s.color)
                    .width(width);
                if dashed {
                    line = line.style(LineStyle::dashed_dense());
                }
                p.line(line);
            }
        }
        SeriesStyle::Points { radius } => {
            let points: PlotPoints = runs
                .into_iter()
                .flatten()
                .map(|i| [s.t_s[i] * 1e3, s.value[i] * scale])
                .collect();
            p.points(
                Points::new(s.name.clone(), points)
                    .shape(MarkerShape::Circle)
                    .radius(radius)
                    .color(s.color),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::finite_runs;

    #[test]
    fn runs_break_at_non_finite_samples() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let v = [1.0, f64::NAN, 2.0, 3.0, f64::INFINITY, 4.0];
        assert_eq!(finite_runs(&t, &v), vec![0..1, 2..4, 5..6]);
        assert!(finite_runs(&[], &[]).is_empty());
    }
}
