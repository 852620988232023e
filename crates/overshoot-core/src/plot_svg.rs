//! # Vector plots of traces: stacked panels on one time axis, as SVG 1.1
//!
//! The app's "Save plots as SVG" (the lab's time axis: Δx with its ±σ
//! band, the P1 track, the residual) and anything else that wants a plot a
//! paper can scale: each panel has its own y range and label, the panels
//! share the x range (the union of their samples, shown in ms), shaded
//! spans (the phases) run through every panel. Lines break at non-finite
//! values; a ±σ band is a filled polygon per finite run. Drawing only
//! (layer 0): no knowledge of fits or recordings.

use std::fmt::Write as _;

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct SvgSeries<'a> {
    pub label: String,
    /// Sample times (s).
    pub t_s: &'a [f64],
    /// Values in the data unit; non-finite = gap.
    pub value: &'a [f64],
    /// ±1σ per sample, drawn as a filled band.
    pub band: Option<&'a [f64]>,
    pub rgb: [u8; 3],
    pub dashed: bool,
}

/// A shaded span of time (s) with its colour and opacity.
#[derive(Clone, Debug)]
pub struct SvgShade {
    pub label: String,
    pub from_s: f64,
    pub to_s: f64,
    pub rgb: [u8; 3],
    pub opacity: f64,
}

/// One panel: its series, y label and the factor from the data unit to
/// the unit shown (e.g. 1e3 for mm shown in µm).
#[derive(Clone, Debug)]
pub struct SvgPanel<'a> {
    pub y_label: String,
    pub y_scale: f64,
    pub series: Vec<SvgSeries<'a>>,
}

const WIDTH: f64 = 1000.0;
const PANEL_H: f64 = 240.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 190.0;
const TOP: f64 = 20.0;
const GAP: f64 = 40.0;

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    Some((lo - pad, hi + pad))
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The stacked panels as an SVG document, `x_label` under the last one.
pub fn panels_svg(x_label: &str, panels: &[SvgPanel<'_>], shades: &[SvgShade]) -> String {
    let n = panels.len().max(1) as f64;
    let height = TOP + n * PANEL_H + (n - 1.0) * GAP + 50.0;
    let x_range = finite_range(
        panels
            .iter()
            .flat_map(|p| p.series.iter())
            .flat_map(|s| s.t_s.iter().map(|t| t * 1e3)),
    )
    .unwrap_or((0.0, 1.0));
    let plot_w = WIDTH - LEFT - RIGHT;
    let px = |t_ms: f64| LEFT + (t_ms - x_range.0) / (x_range.1 - x_range.0) * plot_w;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>"#
    );
    for (k, panel) in panels.iter().enumerate() {
        let top = TOP + k as f64 * (PANEL_H + GAP);
        let bottom = top + PANEL_H;
        let scale = panel.y_scale;
        let y_range = finite_range(panel.series.iter().flat_map(|s| {
            let band = s.band.unwrap_or(&[]);
            s.value.iter().enumerate().flat_map(move |(i, v)| {
                let b = band
                    .get(i)
                    .copied()
                    .filter(|b| b.is_finite())
                    .unwrap_or(0.0);
                [(v - b) * scale, (v + b) * scale]
            })
        }))
        .unwrap_or((-1.0, 1.0));
        let py = |v: f64| bottom - (v * scale - y_range.0) / (y_range.1 - y_range.0) * PANEL_H;
        for s in shades {
            let (a, b) = (
                px(s.from_s * 1e3).max(LEFT),
                px(s.to_s * 1e3).min(LEFT + plot_w),
            );
            if b > a {
                let [r, g, bl] = s.rgb;
                let _ = writeln!(
                    svg,
                    r#"<rect x="{a:.2}" y="{top:.2}" width="{:.2}" height="{PANEL_H}" fill="rgb({r},{g},{bl})" fill-opacity="{:.3}"><title>{}</title></rect>"#,
                    b - a,
                    s.opacity,
                    escape(&s.label)
                );
            }
        }
        let _ = writeln!(
            svg,
            r#"<rect x="{LEFT}" y="{top:.2}" width="{plot_w:.2}" height="{PANEL_H}" fill="none" stroke="black"/>
<text x="{:.2}" y="{:.2}" text-anchor="middle" transform="rotate(-90 {:.2} {:.2})">{}</text>
<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>
<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
            LEFT - 55.0,
            top + PANEL_H / 2.0,
            LEFT - 55.0,
            top + PANEL_H / 2.0,
            escape(&panel.y_label),
            LEFT - 6.0,
            top + 12.0,
            tick(y_range.1),
            LEFT - 6.0,
            bottom,
            tick(y_range.0)
        );
        for (j, s) in panel.series.iter().enumerate() {
            let [r, g, b] = s.rgb;
            let colour = format!("rgb({r},{g},{b})");
            for run in finite_runs(s.t_s, s.value) {
                if let Some(band) = s.band {
                    let mut points = String::new();
                    let upper = run.clone().map(|i| (i, 1.0));
                    let lower = run.clone().rev().map(|i| (i, -1.0));
                    for (i, sign) in upper.chain(lower) {
                        let w = band
                            .get(i)
                            .copied()
                            .filter(|w| w.is_finite())
                            .unwrap_or(0.0);
                        let _ = write!(
                            points,
                            "{:.2},{:.2} ",
                            px(s.t_s[i] * 1e3),
                            py(s.value[i] + sign * w)
                        );
                    }
                    let _ = writeln!(
                        svg,
                        r#"<polygon points="{}" fill="{colour}" fill-opacity="0.2" stroke="none"/>"#,
                        points.trim_end()
                    );
                }
                let mut points = String::new();
                for i in run {
                    let _ = write!(points, "{:.2},{:.2} ", px(s.t_s[i] * 1e3), py(s.value[i]));
                }
                let dash = if s.dashed {
                    r#" stroke-dasharray="6 4""#
                } else {
                    ""
                };
                let _ = writeln!(
                    svg,
                    r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.5"{dash}><title>{}</title></polyline>"#,
                    points.trim_end(),
                    escape(&s.label)
                );
            }
            let ly = top + 16.0 + 18.0 * j as f64;
            let lx = LEFT + plot_w + 12.0;
            let _ = writeln!(
                svg,
                r#"<line x1="{lx:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{colour}" stroke-width="2"/><text x="{:.2}" y="{ly:.2}">{}</text>"#,
                ly - 4.0,
                lx + 20.0,
                ly - 4.0,
                lx + 26.0,
                escape(&s.label)
            );
        }
    }
    let bottom = TOP + n * PANEL_H + (n - 1.0) * GAP;
    let _ = writeln!(
        svg,
        r#"<text x="{LEFT}" y="{:.2}" text-anchor="start">{}</text>
<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>
<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>
</svg>"#,
        bottom + 16.0,
        tick(x_range.0),
        LEFT + plot_w,
        bottom + 16.0,
        tick(x_range.1),
        LEFT + plot_w / 2.0,
        bottom + 36.0,
        escape(x_label)
    );
    svg
}

/// A tick label with 4 significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&v.abs()) {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.3e}")
    }
}

/// The index ranges where both `t` and `v` are finite (at least 2 long).
fn finite_runs(t: &[f64], v: &[f64]) -> Vec<std::ops::Range<usize>> {
    let n = t.len().min(v.len());
    let mut runs = Vec::new();
    let mut start = None;
    for i in 0..=n {
        let ok = i < n && t[i].is_finite() && v[i].is_finite();
        match (ok, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if i - s >= 2 {
                    runs.push(s..i);
                }
                start = None;
            }
            _ => {}
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two panels, a gap in the data, a band and a shade: one polyline per
    /// finite run, a band polygon, the shade in every panel, escaped text.
    #[test]
    fn panels_draw_runs_bands_shades_and_escaped_labels() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 1e-3).collect();
        let mut v: Vec<f64> = t.iter().map(|t| (300.0 * t).sin()).collect();
        v[10] = f64::NAN;
        let sigma = vec![0.05; t.len()];
        let flat = vec![0.0; t.len()];
        let panels = [
            SvgPanel {
                y_label: "Δx (mm)".into(),
                y_scale: 1.0,
                series: vec![SvgSeries {
                    label: "recorded <Δx>".into(),
                    t_s: &t,
                    value: &v,
                    band: Some(&sigma),
                    rgb: [40, 110, 220],
                    dashed: false,
                }],
            },
            SvgPanel {
                y_label: "residual (µm)".into(),
                y_scale: 1e3,
                series: vec![SvgSeries {
                    label: "zero".into(),
                    t_s: &t,
                    value: &flat,
                    band: None,
                    rgb: [150, 150, 150],
                    dashed: true,
                }],
            },
        ];
        let shades = [SvgShade {
            label: "overshoot".into(),
            from_s: 0.004,
            to_s: 0.008,
            rgb: [230, 90, 90],
            opacity: 0.15,
        }];
        let svg = panels_svg("t − t_stop (ms)", &panels, &shades);
        assert!(svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(
            svg.matches("<polyline").count(),
            3,
            "two runs + the flat line"
        );
        assert_eq!(svg.matches("<polygon").count(), 2, "a band per run");
        assert_eq!(
            svg.matches("<title>overshoot</title>").count(),
            2,
            "the shade in both panels"
        );
        assert!(svg.contains("recorded &lt;Δx&gt;") && !svg.contains("<Δx>"));
        assert!(svg.contains("stroke-dasharray"));
        assert!(
            !svg.contains("NaN") && !svg.contains("inf"),
            "no non-finite coordinate"
        );
    }

    #[test]
    fn empty_panels_still_make_a_document() {
        let svg = panels_svg("t", &[], &[]);
        assert!(svg.contains("<svg") && svg.contains("</svg>"));
        assert!(!svg.contains("NaN"));
    }
}
