//! Rendered camera frames of the Purkinje pattern for a pose history.
//!
//! For each frame `k` the exposure `[k/fps, k/fps + exposure]` is sampled at
//! `exposure_samples` mid-points; at each sample the pose is interpolated from
//! the history, all four Purkinje images of every LED are traced exactly, each
//! spot's shape and power come from a traced bundle ([`bundle`]), and the spots
//! are splatted with weight `1/exposure_samples` ([`raster`]): that is the
//! motion blur. Then the frame gets the background, shot noise
//! (`σ² = level · full_well` electrons) and read noise, and is quantised to the
//! PNG bit depth (saturating at full scale).
//!
//! Brightness is relative: the power scale is chosen once so that P1 of the
//! centre LED of the centred eye peaks at `render.p1_peak` of full scale; P2–P4
//! then follow from their Fresnel throughput, image size and blur.
//!
//! Ground truth per frame: the exposure-mean centre of every spot (the point an
//! unbiased centroid converges to), circles fitted to those, and Δx_P4−P1 of the
//! pose at mid-exposure.

pub mod bundle;
pub mod noise;
pub mod output;
pub mod raster;

use super::circle::fit_circle;
use super::error::OpticsError;
use super::pattern::{dx_p4_p1_m, trace_image};
use super::pose::EyePose;
use super::prescription::Prescription;
use super::solve::SolverParams;
use super::trace::{PlacedEye, PurkinjeImage};
use crate::scene::{RenderParams, Scene};
use bundle::{BundleParams, SpotShape, spot_shape};
use noise::SplitMix64;
use raster::{Frame, splat};
use serde::Serialize;

/// Poses at increasing times; linear interpolation between them, held beyond the ends.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoseHistory {
    pub times_s: Vec<f64>,
    pub poses: Vec<EyePose>,
}

impl PoseHistory {
    /// A history; times must increase strictly and match the poses in number.
    pub fn new(times_s: Vec<f64>, poses: Vec<EyePose>) -> Result<PoseHistory, OpticsError> {
        if times_s.is_empty() || times_s.len() != poses.len() {
            return Err(OpticsError::OutOfRange {
                name: "pose history length",
                value: times_s.len() as f64,
                allowed: "at least one time, one pose per time",
            });
        }
        if let Some(w) = times_s
            .windows(2)
            .find(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(OpticsError::OutOfRange {
                name: "pose history time",
                value: w[1],
                allowed: "strictly increasing times",
            });
        }
        Ok(PoseHistory { times_s, poses })
    }

    pub fn at(&self, t_s: f64) -> EyePose {
        let n = self.times_s.len();
        if n == 1 || t_s <= self.times_s[0] {
            return self.poses[0];
        }
        if t_s >= self.times_s[n - 1] {
            return self.poses[n - 1];
        }
        let k = self.times_s.partition_point(|&t| t <= t_s) - 1;
        let w = (t_s - self.times_s[k]) / (self.times_s[k + 1] - self.times_s[k]);
        let (a, b) = (&self.poses[k], &self.poses[k + 1]);
        let lerp = |x: f64, y: f64| x + w * (y - x);
        EyePose {
            lens: super::pose::LensPose {
                tilt_rad: lerp(a.lens.tilt_rad, b.lens.tilt_rad),
                decentration_m: lerp(a.lens.decentration_m, b.lens.decentration_m),
            },
            globe_rad: lerp(a.globe_rad, b.globe_rad),
        }
    }
}

/// Ground truth of one spot: exposure-mean centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpotTruth {
    pub image: PurkinjeImage,
    pub led: usize,
    pub x_px: f64,
    pub y_px: f64,
    pub x_mm: f64,
    pub z_mm: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CircleTruth {
    pub image: PurkinjeImage,
    pub x_px: f64,
    pub y_px: f64,
    pub radius_px: f64,
    pub x_mm: f64,
    pub z_mm: f64,
}

/// What is known exactly about one rendered frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameTruth {
    pub index: usize,
    /// Start of the exposure, s.
    pub time_s: f64,
    pub pose_mid_exposure: EyePose,
    pub spots: Vec<SpotTruth>,
    pub circles: Vec<CircleTruth>,
    /// Δx_P4−P1 of the mid-exposure pose (exact trace), mm.
    pub dx_mm: Option<f64>,
}

/// Frame settings resolved from a scene.
pub struct Renderer {
    pub rx: Prescription,
    pub params: RenderParams,
    pub width: usize,
    pub height: usize,
    pub frame_rate_hz: f64,
    pub exposure_s: f64,
    /// Pixel size at the eye, m.
    pub pixel_m: f64,
    bundle: BundleParams,
    solver: SolverParams,
    /// Power → level scale (see the module doc).
    power_scale: f64,
}

impl Renderer {
    pub fn new(scene: &Scene) -> Result<Renderer, OpticsError> {
        let rx = Prescription::from_scene(scene)?;
        let params = scene.render.clone();
        let bundle = BundleParams {
            numerical_aperture: params.numerical_aperture,
            led_diameter_m: params.led_diameter.si(),
            wavelength_m: rx.wavelength_m,
            focus_y_m: rx.cornea_apex_y_m - params.focus_depth.si(),
            led_plane_y_m: rx.led_plane_y_m,
        };
        let mut r = Renderer {
            pixel_m: rx.pixel_at_eye_m(),
            rx,
            width: scene.camera.width_px as usize,
            height: scene.camera.height_px as usize,
            frame_rate_hz: scene.camera.frame_rate.si(),
            exposure_s: scene.camera.exposure.si(),
            params,
            bundle,
            solver: SolverParams::default(),
            power_scale: 1.0,
        };
        // Calibrate: P1 of the middle LED, centred eye, peaks at p1_peak.
        let shapes = r.spot_shapes(&EyePose::default());
        let mid = r.rx.leds_m.len() / 2;
        let p1 = shapes
            .iter()
            .find(|s| s.image == PurkinjeImage::P1 && s.led == mid)
            .ok_or(OpticsError::TooFewSpots {
                image: PurkinjeImage::P1,
                found: 0,
            })?;
        let px2 = r.pixel_m * r.pixel_m;
        let (a, b, d) = (
            p1.covariance_m2[0][0] / px2 + 1.0 / 12.0,
            p1.covariance_m2[0][1] / px2,
            p1.covariance_m2[1][1] / px2 + 1.0 / 12.0,
        );
        let peak_per_power = 1.0 / (std::f64::consts::TAU * (a * d - b * b).sqrt());
        r.power_scale = r.params.p1_peak / (p1.power * peak_per_power);
        Ok(r)
    }

    /// Every spot of every image for one pose.
    pub fn spot_shapes(&self, pose: &EyePose) -> Vec<SpotShape> {
        let eye = PlacedEye::new(&self.rx, pose);
        let mut out = Vec::with_capacity(4 * self.rx.leds_m.len());
        for image in PurkinjeImage::ALL {
            let pattern = trace_image(&self.rx, &eye, image, &self.solver);
            out.extend(
                pattern
                    .spots
                    .iter()
                    .filter_map(|s| spot_shape(&eye, s, &self.bundle)),
            );
        }
        out
    }

    /// Exposure sample times of frame `index`, s.
    fn sample_times(&self, index: usize, t0_s: f64) -> Vec<f64> {
        let n = self.params.exposure_samples.max(1) as usize;
        let start = t0_s + index as f64 / self.frame_rate_hz;
        (0..n)
            .map(|j| start + (j as f64 + 0.5) / n as f64 * self.exposure_s)
            .collect()
    }

    /// Render frame `index` (exposure starting at `t0_s + index/fps`) into `frame`
    /// (levels, before quantisation) and return its ground truth.
    pub fn render_frame(
        &self,
        history: &PoseHistory,
        index: usize,
        t0_s: f64,
        frame: &mut Frame,
    ) -> FrameTruth {
        frame.data.fill(0.0);
        let times = self.sample_times(index, t0_s);
        let weight = self.power_scale / times.len() as f64;
        let mut sums: Vec<(PurkinjeImage, usize, [f64; 2], usize)> = Vec::new();
        for &t in &times {
            for s in self.spot_shapes(&history.at(t)) {
                splat(frame, self.pixel_m, &s, weight);
                match sums.iter_mut().find(|e| e.0 == s.image && e.1 == s.led) {
                    Some(e) => {
                        e.2[0] += s.center_m[0];
                        e.2[1] += s.center_m[1];
                        e.3 += 1;
                    }
                    None => sums.push((s.image, s.led, s.center_m, 1)),
                }
            }
        }
        self.add_background_and_noise(frame, index);
        let to_px = |p: [f64; 2]| raster::eye_to_pixel(self.width, self.height, self.pixel_m, p);
        let spots: Vec<SpotTruth> = sums
            .iter()
            .map(|&(image, led, sum, n)| {
                let m = [sum[0] / n as f64, sum[1] / n as f64];
                let px = to_px(m);
                SpotTruth {
                    image,
                    led,
                    x_px: px[0],
                    y_px: px[1],
                    x_mm: m[0] * 1e3,
                    z_mm: m[1] * 1e3,
                }
            })
            .collect();
        let circles = PurkinjeImage::ALL
            .iter()
            .filter_map(|&image| {
                let pts: Vec<[f64; 2]> = spots
                    .iter()
                    .filter(|s| s.image == image)
                    .map(|s| [s.x_mm * 1e-3, s.z_mm * 1e-3])
                    .collect();
                let c = fit_circle(&pts)?;
                let px = to_px(c.center_m);
                Some(CircleTruth {
                    image,
                    x_px: px[0],
                    y_px: px[1],
                    radius_px: c.radius_m / self.pixel_m,
                    x_mm: c.center_m[0] * 1e3,
                    z_mm: c.center_m[1] * 1e3,
                })
            })
            .collect();
        let mid = t0_s + index as f64 / self.frame_rate_hz + 0.5 * self.exposure_s;
        let pose_mid = history.at(mid);
        FrameTruth {
            index,
            time_s: t0_s + index as f64 / self.frame_rate_hz,
            pose_mid_exposure: pose_mid,
            spots,
            circles,
            dx_mm: dx_p4_p1_m(&self.rx, &pose_mid, &self.solver)
                .ok()
                .map(|d| d * 1e3),
        }
    }

    /// Background, shot noise and read noise, in place (levels). Rows are
    /// processed in parallel, each with its own generator seeded from
    /// (seed, frame, row), so a frame is reproducible whatever the thread count.
    fn add_background_and_noise(&self, frame: &mut Frame, index: usize) {
        use rayon::prelude::*;
        let p = &self.params;
        let read = (p.read_noise_electrons / p.full_well_electrons) as f32;
        let read2 = read * read;
        let inv_fw = 1.0 / p.full_well_electrons as f32;
        let bg = p.background as f32;
        let sigma_bg = (bg * inv_fw + read2).sqrt();
        let frame_seed = p.noise_seed ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
        frame
            .data
            .par_chunks_mut(frame.width)
            .enumerate()
            .for_each(|(row, line)| {
                let mut rng =
                    SplitMix64::new(frame_seed ^ (row as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
                for v in line.iter_mut() {
                    if *v == 0.0 {
                        // Most pixels hold only the background: one σ for all of them.
                        *v = bg + sigma_bg * rng.normal();
                    } else {
                        let level = (*v + bg).max(0.0);
                        let sigma = (level * inv_fw + read2).sqrt();
                        *v = level + sigma * rng.normal();
                    }
                }
            });
    }

    /// Quantise levels to `bits` (8 or 16), clipping at 0 and full scale.
    pub fn quantize(frame: &Frame, bits: u32, out: &mut Vec<u16>) {
        use rayon::prelude::*;
        let max = ((1u32 << bits) - 1) as f32;
        out.resize(frame.data.len(), 0);
        out.par_chunks_mut(frame.width.max(1))
            .zip(frame.data.par_chunks(frame.width.max(1)))
            .for_each(|(o, d)| {
                for (o, &v) in o.iter_mut().zip(d) {
                    *o = (v * max + 0.5).clamp(0.0, max) as u16;
                }
            });
    }
}

#[cfg(test)]
mod tests;
