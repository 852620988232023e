//! `fit.png`: the recorded Δx (dots), the fitted trace (line) and the
//! weighted residuals (lower panel) on the stop axis — a plain raster plot
//! so a fit can be judged without other software.

use std::path::Path;

use anyhow::{Context, Result};
use image::{Rgb, RgbImage};
use overshoot_core::fit::scene_fit::SceneFitResult;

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

/// Writes the plot of `result` to `path`.
pub fn write_fit_png(path: &Path, result: &SceneFitResult) -> Result<()> {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let t = &result.times_from_stop_s;
    let x = range(t.iter().copied());
    let top = Panel {
        x,
        y: range(result.data_mm.iter().chain(&result.fitted_mm).copied()),
        top: MARGIN / 2,
        bottom: SPLIT,
    };
    let residual: Vec<f64> = (0..t.len())
        .map(|i| (result.fitted_mm[i] - result.data_mm[i]) / result.sigma_mm[i])
        .collect();
    let bottom = Panel {
        x,
        y: range(residual.iter().copied()),
        top: SPLIT + 30,
        bottom: H - MARGIN / 2,
    };
    frame(&mut img, &top);
    frame(&mut img, &bottom);
    for i in 0..t.len() {
        dot(&mut img, top.px(t[i], result.data_mm[i]), Rgb([30, 30, 30]));
        dot(&mut img, bottom.px(t[i], residual[i]), Rgb([200, 60, 40]));
        if i > 0 {
            line(
                &mut img,
                top.px(t[i - 1], result.fitted_mm[i - 1]),
                top.px(t[i], result.fitted_mm[i]),
                Rgb([30, 90, 220]),
            );
        }
    }
    img.save(path)
        .with_context(|| format!("writing {}", path.display()))
}
