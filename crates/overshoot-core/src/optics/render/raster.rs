//! Splatting Gaussian spots onto the sensor grid.
//!
//! Sensor pixel (col, row) has its centre at
//! `x = (col + 0.5 − W/2)·p`, `z = (H/2 − row − 0.5)·p` at the eye
//! (p = pixel pitch / magnification): the camera axis hits the sensor centre,
//! columns grow with +x and rows grow downwards (−z), an erect view.
//! Each spot adds `power · N(d; Σ + p²/12 I)` per pixel (the pixel box
//! approximated by its variance), evaluated within 4.5σ of its centre.

use super::bundle::SpotShape;

/// A monochrome frame of `f32` levels (1.0 = full scale).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: usize,
    pub height: usize,
    pub data: Vec<f32>,
}

impl Frame {
    pub fn new(width: usize, height: usize) -> Frame {
        Frame {
            width,
            height,
            data: vec![0.0; width * height],
        }
    }
}

/// Eye (x, z) in m to fractional pixel (col, row) coordinates (pixel centres at .0).
#[inline]
pub fn eye_to_pixel(width: usize, height: usize, pixel_m: f64, p: [f64; 2]) -> [f64; 2] {
    [
        p[0] / pixel_m + 0.5 * width as f64 - 0.5,
        0.5 * height as f64 - 0.5 - p[1] / pixel_m,
    ]
}

/// Add `scale · power` of `spot`, as a normalised Gaussian, to `frame`.
pub fn splat(frame: &mut Frame, pixel_m: f64, spot: &SpotShape, scale: f64) {
    let c = eye_to_pixel(frame.width, frame.height, pixel_m, spot.center_m);
    let px2 = pixel_m * pixel_m;
    let (sxx, sxy, szz) = (
        spot.covariance_m2[0][0] / px2 + 1.0 / 12.0,
        spot.covariance_m2[0][1] / px2,
        spot.covariance_m2[1][1] / px2 + 1.0 / 12.0,
    );
    // Pixel rows grow with −z: the off-diagonal term changes sign.
    let (a, b, d) = (sxx, -sxy, szz);
    let det = a * d - b * b;
    if det.is_nan() || det <= 0.0 {
        return;
    }
    let (ia, ib, id) = (d / det, -b / det, a / det);
    let amplitude = (scale * spot.power / (std::f64::consts::TAU * det.sqrt())) as f32;
    let (rx, ry) = (4.5 * a.sqrt(), 4.5 * d.sqrt());
    let c0 = ((c[0] - rx).floor().max(0.0)) as usize;
    let c1 = ((c[0] + rx).ceil().min(frame.width as f64 - 1.0)).max(-1.0);
    let r0 = ((c[1] - ry).floor().max(0.0)) as usize;
    let r1 = ((c[1] + ry).ceil().min(frame.height as f64 - 1.0)).max(-1.0);
    if c1 < 0.0 || r1 < 0.0 || c0 as f64 > c1 || r0 as f64 > r1 {
        return;
    }
    let (c1, r1) = (c1 as usize, r1 as usize);
    let (ia, ib, id) = (ia as f32, ib as f32, id as f32);
    let (cx, cy) = (c[0] as f32, c[1] as f32);
    for row in r0..=r1 {
        let dy = row as f32 - cy;
        let line = &mut frame.data[row * frame.width..(row + 1) * frame.width];
        for (col, v) in line.iter_mut().enumerate().take(c1 + 1).skip(c0) {
            let dx = col as f32 - cx;
            let q = ia * dx * dx + 2.0 * ib * dx * dy + id * dy * dy;
            *v += amplitude * (-0.5 * q).exp();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::PurkinjeImage;

    #[test]
    fn a_splat_integrates_to_its_power_and_centres_where_it_should() {
        let mut f = Frame::new(64, 48);
        let pixel = 20e-6;
        let spot = SpotShape {
            led: 0,
            image: PurkinjeImage::P1,
            center_m: [3.3e-5, -4.1e-5],
            covariance_m2: [[(40e-6f64).powi(2), 2e-10], [2e-10, (30e-6f64).powi(2)]],
            power: 2.0,
        };
        splat(&mut f, pixel, &spot, 1.5);
        let total: f64 = f.data.iter().map(|&v| v as f64).sum();
        assert!((total - 3.0).abs() < 1e-3, "{total}");
        let (mut mx, mut my) = (0.0, 0.0);
        for (i, &v) in f.data.iter().enumerate() {
            mx += (i % 64) as f64 * v as f64;
            my += (i / 64) as f64 * v as f64;
        }
        let c = eye_to_pixel(64, 48, pixel, spot.center_m);
        assert!((mx / total - c[0]).abs() < 1e-3 && (my / total - c[1]).abs() < 1e-3);
        // +x is to the right of the sensor centre, +z above it.
        assert!(c[0] > 31.5 && c[1] > 23.5);
    }
}
