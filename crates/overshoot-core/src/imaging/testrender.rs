//! An independent test renderer of Purkinje frames with exact known truth
//! (a second renderer beside the physically based one in `optics`): it draws
//! what a detector must survive, not what the eye does.
//!
//! Image model, in DN: I = clip(round(B + g·x + Σ spots ⊛ blur + noise)).
//! Spots are symmetric about their centre, so the centre is the truth:
//!
//! - Gaussian, peak A, σ: integrated exactly over each pixel with erf
//!   (pixel (i, j) covers [i − ½, i + ½] × [j − ½, j + ½]); blur of σ_b is
//!   exact (σ² → σ² + σ_b², A → A σ²/(σ² + σ_b²)).
//! - Top-hat (disc of radius R) and annulus (R_in..R_out): 8×8 supersampled,
//!   then blurred by a separable discrete Gaussian.
//!
//! Noise: read noise σ_r [DN] plus shot noise of variance `shot_gain`·signal;
//! saturation by clipping at 2^bits − 1. Rings: `n_leds` spots at angles
//! θ_k = θ₀ + k·span/(n − 1) on a circle; P4 is drawn inverted (θ + 180°).
//! Clutter: P2 (a dim copy of the P1 ring at 0.85 of its radius), P3 (a large
//! dim blurred ring at 1.8× radius), and stray reflections.
//!
//! Camera conditions (issue 17): motion blur — every spot drawn at
//! `motion_steps` evenly spaced positions along the segment ± `motion_px`/2
//! about its centre, each with 1/steps of its amplitude (the mean position,
//! i.e. the truth, stays the centre); vignetting — background and signal
//! multiplied by V = 1 − v·ρ², ρ the distance from the frame centre over the
//! half-diagonal, before the noise (shot noise follows the attenuated
//! signal).
//!
//! Units: pixels and DN.

use super::frame::Frame;
use super::rng::Rng;
use serde::{Deserialize, Serialize};

/// Shape of a rendered spot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SpotShape {
    Gaussian { sigma_px: f64 },
    TopHat { radius_px: f64 },
    Annulus { r_inner_px: f64, r_outer_px: f64 },
}

/// One ring of LED reflections.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RingSpec {
    pub center_x_px: f64,
    pub center_y_px: f64,
    pub radius_px: f64,
    pub n_leds: usize,
    /// Angle of the first LED [deg] (0 = +x, 90 = +y i.e. down).
    pub start_angle_deg: f64,
    /// Angular span of the LEDs [deg].
    pub span_deg: f64,
    /// Peak value above background [DN] before blur.
    pub amplitude_dn: f64,
    pub shape: SpotShape,
    /// LEDs not drawn (indices 0..n_leds).
    pub missing: Vec<usize>,
}

impl RingSpec {
    /// Spot centres of the drawn LEDs.
    pub fn spot_centres(&self) -> Vec<(f64, f64)> {
        (0..self.n_leds)
            .filter(|k| !self.missing.contains(k))
            .map(|k| {
                let t = if self.n_leds > 1 {
                    k as f64 / (self.n_leds - 1) as f64
                } else {
                    0.0
                };
                let a = (self.start_angle_deg + t * self.span_deg).to_radians();
                (
                    self.center_x_px + self.radius_px * a.cos(),
                    self.center_y_px + self.radius_px * a.sin(),
                )
            })
            .collect()
    }
}

/// A stray reflection.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stray {
    pub x_px: f64,
    pub y_px: f64,
    pub amplitude_dn: f64,
    pub sigma_px: f64,
}

/// Everything a rendered frame depends on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderSpec {
    pub width_px: u32,
    pub height_px: u32,
    /// 8..=16.
    pub bit_depth: u8,
    pub background_dn: f64,
    /// Horizontal background gradient [DN/px].
    pub gradient_dn_per_px: f64,
    pub p1: RingSpec,
    pub p4: RingSpec,
    /// Draw P2 (dim, 0.85× radius copy of P1) with this amplitude factor (0 = off).
    pub p2_factor: f64,
    /// Draw P3 (large, 1.8× radius, σ 6 px) with this amplitude factor (0 = off).
    pub p3_factor: f64,
    pub strays: Vec<Stray>,
    pub blur_sigma_px: f64,
    pub read_noise_dn: f64,
    /// Shot-noise variance per DN of signal.
    pub shot_gain: f64,
    pub seed: u64,
    /// Motion of every spot during the exposure [px] (x, y); (0, 0) = none.
    #[serde(default)]
    pub motion_px: (f64, f64),
    /// Vignetting v: relative loss at the frame corners (0 = none).
    #[serde(default)]
    pub vignetting: f64,
}

/// Exact truth of a rendered frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderTruth {
    pub p1_x_px: f64,
    pub p1_y_px: f64,
    pub p4_x_px: f64,
    pub p4_y_px: f64,
    /// P4 − P1 horizontal distance [px].
    pub dx_px: f64,
}

impl RenderSpec {
    /// The study-like nominal frame: 1280×1024, 8-bit, P1 ring radius 75 px
    /// (1.5 mm at 20 µm/px) peak 200 DN σ 2 px, P4 ring radius 60 px peak
    /// 90 DN σ 2 px inverted, background 12 DN, read noise 2 DN, shot gain 0.05,
    /// blur 0.5 px, P2 at 0.08, P3 at 0.1, two strays.
    pub fn nominal() -> Self {
        let ring = |cx, cy, r, a0, amp| RingSpec {
            center_x_px: cx,
            center_y_px: cy,
            radius_px: r,
            n_leds: 7,
            start_angle_deg: a0,
            span_deg: 180.0,
            amplitude_dn: amp,
            shape: SpotShape::Gaussian { sigma_px: 2.0 },
            missing: Vec::new(),
        };
        RenderSpec {
            width_px: 1280,
            height_px: 1024,
            bit_depth: 8,
            background_dn: 12.0,
            gradient_dn_per_px: 0.004,
            p1: ring(640.3, 512.6, 75.0, 90.0, 200.0),
            p4: ring(652.1, 515.2, 60.0, 270.0, 90.0),
            p2_factor: 0.08,
            p3_factor: 0.1,
            strays: vec![
                Stray {
                    x_px: 300.0,
                    y_px: 250.0,
                    amplitude_dn: 220.0,
                    sigma_px: 1.5,
                },
                Stray {
                    x_px: 980.0,
                    y_px: 800.0,
                    amplitude_dn: 120.0,
                    sigma_px: 3.0,
                },
            ],
            blur_sigma_px: 0.5,
            read_noise_dn: 2.0,
            shot_gain: 0.05,
            seed: 1,
            motion_px: (0.0, 0.0),
            vignetting: 0.0,
        }
    }

    /// The same scene at another bit depth: every DN quantity (background,
    /// gradient, amplitudes, read noise) scaled by 2^(bits − 8), the shot
    /// gain too (variance per DN of signal), so frames look alike with
    /// finer quantisation.
    pub fn at_bit_depth(mut self, bits: u8) -> Self {
        let k = 2f64.powi(bits as i32 - 8);
        self.bit_depth = bits;
        self.background_dn *= k;
        self.gradient_dn_per_px *= k;
        self.p1.amplitude_dn *= k;
        self.p4.amplitude_dn *= k;
        for s in &mut self.strays {
            s.amplitude_dn *= k;
        }
        self.read_noise_dn *= k;
        self.shot_gain *= k;
        self
    }

    /// Move both rings so that P1 is at (x, y) and P4 − P1 = (dx, dy).
    pub fn place(&mut self, p1_x_px: f64, p1_y_px: f64, dx_px: f64, dy_px: f64) {
        self.p1.center_x_px = p1_x_px;
        self.p1.center_y_px = p1_y_px;
        self.p4.center_x_px = p1_x_px + dx_px;
        self.p4.center_y_px = p1_y_px + dy_px;
    }

    pub fn truth(&self) -> RenderTruth {
        RenderTruth {
            p1_x_px: self.p1.center_x_px,
            p1_y_px: self.p1.center_y_px,
            p4_x_px: self.p4.center_x_px,
            p4_y_px: self.p4.center_y_px,
            dx_px: self.p4.center_x_px - self.p1.center_x_px,
        }
    }
}

/// Abramowitz–Stegun 7.1.26 erf (|error| < 1.5e-7).
pub(crate) fn erf(x: f64) -> f64 {
    let s = x.signum();
    let x = x.abs();
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let y = 1.0
        - (((((1.061_405_429 * t - 1.453_152_027) * t) + 1.421_413_741) * t - 0.284_496_736) * t
            + 0.254_829_592)
            * t
            * (-x * x).exp();
    s * y
}

/// Add a spot into the float canvas.
#[allow(clippy::too_many_arguments)]
fn add_spot(
    canvas: &mut [f64],
    w: usize,
    h: usize,
    cx: f64,
    cy: f64,
    amp: f64,
    shape: SpotShape,
    blur: f64,
) {
    match shape {
        SpotShape::Gaussian { sigma_px } => {
            let s2 = sigma_px * sigma_px + blur * blur;
            let s = s2.sqrt();
            let a = amp * sigma_px * sigma_px / s2;
            let reach = (5.0 * s).ceil() as i64 + 1;
            let (x0, x1) = (
                ((cx as i64) - reach).max(0),
                ((cx as i64) + reach).min(w as i64 - 1),
            );
            let (y0, y1) = (
                ((cy as i64) - reach).max(0),
                ((cy as i64) + reach).min(h as i64 - 1),
            );
            let k = 1.0 / (s * std::f64::consts::SQRT_2);
            let fx: Vec<f64> = (x0..=x1)
                .map(|i| erf((i as f64 + 0.5 - cx) * k) - erf((i as f64 - 0.5 - cx) * k))
                .collect();
            let scale = a * std::f64::consts::FRAC_PI_2 * s2;
            for j in y0..=y1 {
                let fy = erf((j as f64 + 0.5 - cy) * k) - erf((j as f64 - 0.5 - cy) * k);
                let row = &mut canvas[j as usize * w..];
                for (n, i) in (x0..=x1).enumerate() {
                    row[i as usize] += scale * fx[n] * fy;
                }
            }
        }
        SpotShape::TopHat { radius_px } => {
            add_disc(canvas, w, h, cx, cy, amp, 0.0, radius_px, blur)
        }
        SpotShape::Annulus {
            r_inner_px,
            r_outer_px,
        } => add_disc(canvas, w, h, cx, cy, amp, r_inner_px, r_outer_px, blur),
    }
}

#[allow(clippy::too_many_arguments)]
fn add_disc(
    canvas: &mut [f64],
    w: usize,
    h: usize,
    cx: f64,
    cy: f64,
    amp: f64,
    r_in: f64,
    r_out: f64,
    blur: f64,
) {
    const SS: usize = 8;
    let pad = (4.0 * blur).ceil() as i64 + 1;
    let reach = r_out.ceil() as i64 + pad;
    let (x0, y0) = (cx.round() as i64 - reach, cy.round() as i64 - reach);
    let n = (2 * reach + 1) as usize;
    let mut patch = vec![0.0; n * n];
    for py in 0..n {
        for px in 0..n {
            let (gx, gy) = (x0 + px as i64, y0 + py as i64);
            let mut hit = 0usize;
            for sy in 0..SS {
                for sx in 0..SS {
                    let x = gx as f64 - 0.5 + (sx as f64 + 0.5) / SS as f64 - cx;
                    let y = gy as f64 - 0.5 + (sy as f64 + 0.5) / SS as f64 - cy;
                    let r2 = x * x + y * y;
                    if r2 <= r_out * r_out && r2 >= r_in * r_in {
                        hit += 1;
                    }
                }
            }
            patch[py * n + px] = amp * hit as f64 / (SS * SS) as f64;
        }
    }
    if blur > 0.0 {
        let kr = (4.0 * blur).ceil() as i64;
        let mut k: Vec<f64> = (-kr..=kr)
            .map(|d| (-(d * d) as f64 / (2.0 * blur * blur)).exp())
            .collect();
        let ks: f64 = k.iter().sum();
        k.iter_mut().for_each(|v| *v /= ks);
        for pass in 0..2 {
            let src = patch.clone();
            for py in 0..n {
                for px in 0..n {
                    let mut acc = 0.0;
                    for (m, kv) in k.iter().enumerate() {
                        let d = m as i64 - kr;
                        let (qx, qy) = if pass == 0 {
                            (px as i64 + d, py as i64)
                        } else {
                            (px as i64, py as i64 + d)
                        };
                        if qx >= 0 && qy >= 0 && (qx as usize) < n && (qy as usize) < n {
                            acc += kv * src[qy as usize * n + qx as usize];
                        }
                    }
                    patch[py * n + px] = acc;
                }
            }
        }
    }
    for py in 0..n {
        for px in 0..n {
            let (gx, gy) = (x0 + px as i64, y0 + py as i64);
            if gx >= 0 && gy >= 0 && (gx as usize) < w && (gy as usize) < h {
                canvas[gy as usize * w + gx as usize] += patch[py * n + px];
            }
        }
    }
}

/// Draw a spot, smeared over the exposure when the spec moves (see the
/// module doc).
fn add_moving_spot(
    canvas: &mut [f64],
    spec: &RenderSpec,
    cx: f64,
    cy: f64,
    amp: f64,
    shape: SpotShape,
) {
    let (w, h) = (spec.width_px as usize, spec.height_px as usize);
    let blur = spec.blur_sigma_px.max(0.0);
    let (mx, my) = spec.motion_px;
    let steps = motion_steps(mx.hypot(my));
    for k in 0..steps {
        let t = (k as f64 + 0.5) / steps as f64 - 0.5;
        add_spot(
            canvas,
            w,
            h,
            cx + t * mx,
            cy + t * my,
            amp / steps as f64,
            shape,
            blur,
        );
    }
}

/// Positions a smear of `length_px` is drawn at (4 per pixel, ≥ 1).
fn motion_steps(length_px: f64) -> usize {
    if length_px > 0.0 {
        (4.0 * length_px).ceil() as usize + 1
    } else {
        1
    }
}

/// The noise-free signal of one ring (spots above background, before
/// vignetting) [DN], on the spec's frame.
pub fn ring_signal_dn(spec: &RenderSpec, ring: &RingSpec) -> Vec<f64> {
    let mut canvas = vec![0.0f64; spec.width_px as usize * spec.height_px as usize];
    for (x, y) in ring.spot_centres() {
        add_moving_spot(&mut canvas, spec, x, y, ring.amplitude_dn, ring.shape);
    }
    canvas
}

/// The noise-free signal of everything drawn (rings, P2, P3, strays),
/// before background and vignetting [DN].
pub fn signal_dn(spec: &RenderSpec) -> Vec<f64> {
    let mut canvas = vec![0.0f64; spec.width_px as usize * spec.height_px as usize];
    for ring in [&spec.p1, &spec.p4] {
        for (x, y) in ring.spot_centres() {
            add_moving_spot(&mut canvas, spec, x, y, ring.amplitude_dn, ring.shape);
        }
    }
    let clutter = [
        (spec.p2_factor, 0.85, (0.7, 0.0), 1.5),
        (spec.p3_factor, 1.8, (5.0, -3.0), 6.0),
    ];
    for (factor, scale, (ox, oy), sigma_px) in clutter {
        if factor <= 0.0 {
            continue;
        }
        let mut c = spec.p1.clone();
        c.radius_px *= scale;
        c.center_x_px += ox;
        c.center_y_px += oy;
        c.missing.clear();
        for (x, y) in c.spot_centres() {
            let amp = spec.p1.amplitude_dn * factor;
            add_moving_spot(
                &mut canvas,
                spec,
                x,
                y,
                amp,
                SpotShape::Gaussian { sigma_px },
            );
        }
    }
    for s in &spec.strays {
        let shape = SpotShape::Gaussian {
            sigma_px: s.sigma_px,
        };
        add_moving_spot(&mut canvas, spec, s.x_px, s.y_px, s.amplitude_dn, shape);
    }
    canvas
}

/// Vignetting factor V of pixel (x, y) (1 without vignetting).
pub fn vignetting_at(spec: &RenderSpec, x: usize, y: usize) -> f64 {
    if spec.vignetting == 0.0 {
        return 1.0;
    }
    let (cx, cy) = (
        (spec.width_px as f64 - 1.0) / 2.0,
        (spec.height_px as f64 - 1.0) / 2.0,
    );
    let rho2 = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)) / (cx * cx + cy * cy).max(1.0);
    1.0 - spec.vignetting * rho2
}

/// Noise-free expected value of pixel `i` given its signal `s` [DN]
/// (background, gradient, vignetting; before noise and clipping).
pub fn expected_dn(spec: &RenderSpec, i: usize, s: f64) -> f64 {
    let w = spec.width_px as usize;
    let (x, y) = (i % w, i / w);
    vignetting_at(spec, x, y) * (spec.background_dn + spec.gradient_dn_per_px * x as f64 + s)
}

/// Noise variance of a pixel whose expected value holds `signal_dn` of
/// spot signal (after vignetting) [DN²].
pub fn noise_variance(spec: &RenderSpec, signal_dn: f64) -> f64 {
    spec.read_noise_dn.powi(2) + spec.shot_gain * signal_dn.max(0.0)
}

/// Render one frame and its truth.
pub fn render(spec: &RenderSpec, index: usize) -> (Frame, RenderTruth) {
    let w = spec.width_px as usize;
    let canvas = signal_dn(spec);
    let full = ((1u32 << spec.bit_depth) - 1) as f64;
    let mut rng = Rng::new(spec.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ index as u64);
    let noisy = spec.read_noise_dn > 0.0 || spec.shot_gain > 0.0;
    let values = canvas.iter().enumerate().map(|(i, &s)| {
        let x = (i % w) as f64;
        let mut v = spec.background_dn + spec.gradient_dn_per_px * x + s;
        let mut s = s;
        if spec.vignetting != 0.0 {
            let g = vignetting_at(spec, i % w, i / w);
            v *= g;
            s *= g;
        }
        if noisy {
            v += noise_variance(spec, s).sqrt() * rng.normal();
        }
        v.round().clamp(0.0, full)
    });
    let frame = if spec.bit_depth <= 8 {
        Frame::from_u8(
            index,
            spec.width_px,
            spec.height_px,
            values.map(|v| v as u8).collect(),
        )
    } else {
        Frame::from_u16(
            index,
            spec.width_px,
            spec.height_px,
            spec.bit_depth,
            values.map(|v| v as u16).collect(),
        )
    }
    .expect("render: consistent frame size");
    (frame, spec.truth())
}

/// `n` nominal 1280×1024 frames with slowly varying placements (bench data),
/// rendered in parallel.
pub fn nominal_sequence(n: usize) -> Vec<Frame> {
    nominal_sequence_at_depth(n, 8)
}

/// [`nominal_sequence`] rendered at `bits` per pixel
/// ([`RenderSpec::at_bit_depth`]).
pub fn nominal_sequence_at_depth(n: usize, bits: u8) -> Vec<Frame> {
    use rayon::prelude::*;
    (0..n)
        .into_par_iter()
        .map(|i| nominal_sequence_frame(i, 1280, 1024, bits))
        .collect()
}

/// Frame `i` of the nominal sequence on a `width_px`×`height_px` sensor:
/// the rings placed about the centre as in [`nominal_sequence_at_depth`]
/// (which is this at 1280×1024), strays kept only where they fall inside.
/// Rings need at least about 240×200 px.
pub fn nominal_sequence_frame(i: usize, width_px: u32, height_px: u32, bits: u8) -> Frame {
    let mut s = RenderSpec::nominal().at_bit_depth(bits);
    s.width_px = width_px;
    s.height_px = height_px;
    s.strays
        .retain(|st| st.x_px < width_px as f64 && st.y_px < height_px as f64);
    s.seed = 11 + i as u64;
    let k = i as f64;
    s.place(
        0.5 * width_px as f64 + 30.0 * (k * 0.37).sin(),
        0.5 * height_px as f64 + 20.0 * (k * 0.23).cos(),
        11.0 + 5.0 * (k * 0.1).sin(),
        2.6,
    );
    render(&s, i).0
}
