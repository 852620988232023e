//! # Plain raster plots of the reports (`fit.png`, `traces.png`, `where.png`)
//!
//! Drawing only (layer 0: it knows traces and bars, not fits); the fit's
//! and the diagnosis's report sets call it.
//!
//! The recorded Δx (dots), fitted traces (lines) and the weighted
//! residuals (lower panel) on the stop axis, and bars of the diagnosis's
//! per-phase excess — so a fit or a diagnosis can be judged without other
//! software. The plots are encoded in memory, so that the CLI and the app
//! write them with their other outputs in one atomic set
//! ([`crate::atomic_io`]).

use image::{Rgb, RgbImage};

/// A plot could not be encoded.
#[derive(Debug, thiserror::Error)]
#[error("encoding a PNG plot: {0}")]
pub struct PlotError(#[from] image::ImageError);

type Result<T> = std::result::Result<T, PlotError>;

const W: u32 = 1000;
const H: u32 = 700;
const SPLIT: u32 = 480;
const MARGIN: u32 = 50;

/// Maps data coordinates to pixels in one panel.
struct Panel {
    x: (f64, f64),
    y: (f64, f64),
    top: u32,
    bottom: u32,
}

impl Panel {
    fn px(&self, x: f64, y: f64) -> Option<(u32, u32)> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        let px = MARGIN as f64 + fx * (W - 2 * MARGIN) as f64;
        let py = self.bottom as f64 - fy * (self.bottom - self.top) as f64;
        (px >= 0.0 && py >= 0.0 && px < W as f64 && py < H as f64).then_some((px as u32, py as u32))
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if hi.is_nan() || lo.is_nan() || hi <= lo {
        return (lo - 1.0, lo + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn dot(img: &mut RgbImage, p: Option<(u32, u32)>, c: Rgb<u8>) {
    if let Some((x, y)) = p {
        for dx in 0..3 {
            for dy in 0..3 {
                let (a, b) = (x + dx, y + dy);
                if a < W && b < H {
                    img.put_pixel(a, b, c);
                }
            }
        }
    }
}

fn line(img: &mut RgbImage, a: Option<(u32, u32)>, b: Option<(u32, u32)>, c: Rgb<u8>) {
    let (Some(a), Some(b)) = (a, b) else { return };
    let n = (a.0.abs_diff(b.0)).max(a.1.abs_diff(b.1)).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let x = a.0 as f64 + t * (b.0 as f64 - a.0 as f64);
        let y = a.1 as f64 + t * (b.1 as f64 - a.1 as f64);
        for w in 0..2 {
            let (px, py) = (x as u32 + w, y as u32);
            if px < W && py < H {
                img.put_pixel(px, py, c);
            }
        }
    }
}

fn frame(img: &mut RgbImage, p: &Panel) {
    let grey = Rgb([160, 160, 160]);
    for x in MARGIN..W - MARGIN {
        img.put_pixel(x, p.top, grey);
        img.put_pixel(x, p.bottom, grey);
    }
    for y in p.top..=p.bottom {
        img.put_pixel(MARGIN, y, grey);
        img.put_pixel(W - MARGIN, y, grey);
    }
    // zero lines
    line(
        img,
        p.px(p.x.0, 0.0),
        p.px(p.x.1, 0.0),
        Rgb([220, 220, 220]),
    );
    line(
        img,
        p.px(0.0, p.y.0),
        p.px(0.0, p.y.1),
        Rgb([220, 220, 220]),
    );
}

/// Data (dots) and any number of model traces (lines, one colour each) on
/// the stop axis, and below them each trace's residual `(model − data)/σ`
/// in its colour.
pub fn traces_png(
    t: &[f64],
    data_mm: &[f64],
    sigma_mm: &[f64],
    lines: &[(&[f64], [u8; 3])],
) -> Result<Vec<u8>> {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let x = range(t.iter().copied());
    let top = Panel {
        x,
        y: range(
            data_mm
                .iter()
                .chain(lines.iter().flat_map(|(l, _)| l.iter()))
                .copied(),
        ),
        top: MARGIN / 2,
        bottom: SPLIT,
    };
    let residuals: Vec<Vec<f64>> = lines
        .iter()
        .map(|(l, _)| {
            (0..t.len())
                .map(|i| (l[i] - data_mm[i]) / sigma_mm[i])
                .collect()
        })
        .collect();
    let bottom = Panel {
        x,
        y: range(residuals.iter().flatten().copied()),
        top: SPLIT + 30,
        bottom: H - MARGIN / 2,
    };
    frame(&mut img, &top);
    frame(&mut img, &bottom);
    for i in 0..t.len() {
        dot(&mut img, top.px(t[i], data_mm[i]), Rgb([30, 30, 30]));
        for ((l, c), r) in lines.iter().zip(&residuals) {
            dot(&mut img, bottom.px(t[i], r[i]), Rgb(*c));
            if i > 0 {
                line(
                    &mut img,
                    top.px(t[i - 1], l[i - 1]),
                    top.px(t[i], l[i]),
                    Rgb(*c),
                );
            }
        }
    }
    encode_png(&img)
}

/// A bar per labelled value (e.g. a phase's residual z), positive up,
/// red where `flagged`.
pub fn bars_png(bars: &[(String, f64, bool)]) -> Result<Vec<u8>> {
    const BW: u32 = 800;
    const BH: u32 = 400;
    let mut img = RgbImage::from_pixel(BW, BH, Rgb([255, 255, 255]));
    let max = bars
        .iter()
        .map(|b| b.1.abs())
        .filter(|v| v.is_finite())
        .fold(1.0, f64::max);
    let zero = BH / 2;
    let n = bars.len().max(1) as u32;
    let slot = (BW - 2 * MARGIN) / n;
    for x in MARGIN..BW - MARGIN {
        img.put_pixel(x, zero, Rgb([120, 120, 120]));
    }
    for (k, (_, v, flagged)) in bars.iter().enumerate() {
        if !v.is_finite() {
            continue;
        }
        let h = ((v.abs() / max) * (zero - MARGIN) as f64) as u32;
        let (y0, y1) = if *v >= 0.0 {
            (zero - h, zero)
        } else {
            (zero, zero + h)
        };
        let c = if *flagged {
            Rgb([200, 60, 40])
        } else {
            Rgb([90, 120, 200])
        };
        let x0 = MARGIN + k as u32 * slot + slot / 5;
        for x in x0..x0 + 3 * slot / 5 {
            for y in y0..=y1.min(BH - 1) {
                img.put_pixel(x, y, c);
            }
        }
    }
    encode_png(&img)
}

/// The image as PNG bytes.
fn encode_png(img: &RgbImage) -> Result<Vec<u8>> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)?;
    Ok(bytes.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decoded(png: &[u8]) -> RgbImage {
        image::load_from_memory(png).expect("a PNG").to_rgb8()
    }

    /// A trace plot with a rejected (NaN) frame and a flat model still
    /// draws: data dots and the model line in its colour.
    #[test]
    fn a_trace_plot_draws_data_and_model_in_their_colours() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 1e-3).collect();
        let mut data: Vec<f64> = t.iter().map(|t| (40.0 * t).sin()).collect();
        data[7] = f64::NAN;
        let sigma = vec![0.01; t.len()];
        let model: Vec<f64> = t.iter().map(|t| (40.0 * t).sin() * 0.9).collect();
        let img = decoded(&traces_png(&t, &data, &sigma, &[(&model, [230, 120, 20])]).unwrap());
        assert_eq!((img.width(), img.height()), (W, H));
        assert!(img.pixels().any(|p| p.0 == [230, 120, 20]), "model line");
        let flat = vec![0.0; t.len()];
        assert!(traces_png(&t, &flat, &sigma, &[(&flat, [1, 2, 3])]).is_ok());
    }

    /// Bars: a flagged one in red, a plain one in blue, a NaN one skipped.
    #[test]
    fn bars_are_coloured_by_their_flag() {
        let bars = vec![
            ("a".to_string(), 3.0, true),
            ("b".to_string(), -1.0, false),
            ("c".to_string(), f64::NAN, false),
        ];
        let img = decoded(&bars_png(&bars).unwrap());
        assert!(img.pixels().any(|p| p.0 == [200, 60, 40]));
        assert!(img.pixels().any(|p| p.0 == [90, 120, 200]));
        assert!(decoded(&bars_png(&[]).unwrap()).width() > 0);
    }
}
