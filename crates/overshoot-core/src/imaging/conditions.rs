//! The condition matrix of issue 17: the detector on frames of the imaging
//! test renderer ([`super::testrender`], independent of `optics::render`)
//! under one camera condition at a time, and all of them at once, each
//! written to a real container and read back through [`super::open_video`]
//! and [`super::analyze_source`] (so the bit-depth inference runs as it
//! would on a user's recording).
//!
//! Conditions: bit depth (8, 10, 12, 14, 16) × container (8-bit PNG,
//! 16-bit PNG with the data in the low or the high bits, TIFF, MRAW where it
//! holds the depth); read noise; spot shape (Gaussian, ring, defocused
//! disc); P1 saturated; clutter (large P3-like blobs, a bright stray
//! reflection beside the pattern and a dim one near P4); one LED missing in
//! every third frame; motion blur; vignetting; and the hardest combination.
//! Frames are 420×420 crops of the study scene placed at random sub-pixel
//! positions ([`super::accuracy::random_placement`]); every DN quantity is
//! scaled by 2^(bits − 8) ([`RenderSpec::at_bit_depth`]), so a row's
//! conditions look alike at every depth.
//!
//! Per row: RMS and bias of the Δx and P1-centre-x errors over the frames
//! used [µm at the eye], the share of frames used, the rejection reasons,
//! and the Cramér–Rao bound of Δx ([`super::crb`], on the first frame's
//! scene; `None` where P1 clips). Targets (issue 17): RMS ≤ 1.5 µm and
//! |bias| ≤ 0.3 µm on clean cells (the nominal noise with one condition),
//! RMS ≤ 4 µm on the combined cell, ≥ 95 % of the frames used on every
//! cell (both patterns are plainly visible on all of them). Noisier cells
//! (read noise above nominal) are held to the share and to
//! RMS ≤ 1.5 µm + 2·CRB. The `dim P4` group (P4 at 25 DN, as on the traced
//! frames, where P2's end spots cross P4's) is reported, not held to the
//! accuracy targets: the detector misses them there (BENCHMARKS.md).

use super::accuracy::{random_placement, study_template};
use super::crb::dx_crb_px;
use super::diagnose::OutcomeCounts;
use super::error::{ImagingError, Result};
use super::frame::{Frame, Pixels};
use super::mraw::{HeaderKind, MrawWriter};
use super::testrender::{RenderSpec, RenderTruth, SpotShape, Stray, render};
use super::tiff_stack::write_tiff_stack;
use super::{AnalyzeOptions, MetadataOverrides, analyze_source, open_video};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How the frames are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Container {
    /// Folder of 8-bit PNGs (8-bit data only).
    Png8,
    /// Folder of 16-bit PNGs, data in the low bits (0…2^b − 1).
    Png16,
    /// Folder of 16-bit PNGs, data shifted into the high bits.
    Png16Msb,
    /// Multi-page TIFF, 8-bit pages for 8-bit data, else 16-bit.
    Tiff,
    /// Photron MRAW at the data's depth (8, 12 or 16 bits).
    Mraw,
}

impl Container {
    pub fn name(&self) -> &'static str {
        match self {
            Container::Png8 => "PNG 8-bit",
            Container::Png16 => "PNG 16-bit",
            Container::Png16Msb => "PNG 16-bit, MSB-aligned",
            Container::Tiff => "TIFF",
            Container::Mraw => "MRAW",
        }
    }
}

/// Which target a cell is held to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// RMS ≤ 1.5 µm, |bias| ≤ 0.3 µm, ≥ 95 % used.
    Clean,
    /// ≥ 95 % used, RMS ≤ 1.5 µm + 2·CRB, |bias| ≤ 0.3 µm.
    Noisy,
    /// RMS ≤ 4 µm, ≥ 95 % used.
    Combined,
    /// Reported, held to ≥ 95 % used only (a known weakness, see
    /// BENCHMARKS.md).
    Stress,
}

/// One cell of the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    pub group: &'static str,
    pub label: String,
    pub bits: u8,
    pub container: Container,
    /// The scene at 8-bit DN scale (scaled to `bits` when rendered).
    pub spec: RenderSpec,
    /// LED `.1` is off in every `.0`-th frame (frames 0, n, 2n, …).
    pub missing_every: Option<(usize, usize)>,
    /// Add a bright stray just outside P1 and a dim one inside P4
    /// ([`add_strays_beside_pattern`]).
    pub strays_by_pattern: bool,
    pub target: Target,
}

/// Result of one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatrixRow {
    pub group: String,
    pub label: String,
    pub bits: u8,
    pub container: Container,
    pub frames: usize,
    pub used: usize,
    pub rms_dx_um: f64,
    pub bias_dx_um: f64,
    pub rms_p1_um: f64,
    pub bias_p1_um: f64,
    /// Cramér–Rao bound of Δx [µm] (None where not computable).
    pub crb_dx_um: Option<f64>,
    pub rejections: OutcomeCounts,
    pub target: Target,
}

/// Largest |bias| of clean and noisy cells [µm].
pub const BIAS_TARGET_UM: f64 = 0.3;
/// Largest RMS of clean cells [µm].
pub const CLEAN_RMS_TARGET_UM: f64 = 1.5;
/// Largest RMS of the combined cell [µm].
pub const COMBINED_RMS_TARGET_UM: f64 = 4.0;
/// Smallest share of frames used.
pub const USED_TARGET: f64 = 0.95;

impl MatrixRow {
    pub fn share_used(&self) -> f64 {
        self.used as f64 / self.frames.max(1) as f64
    }

    /// Whether the row meets its target. `bias_slack_um` widens the bias
    /// limit for the sampling error of a short run (tests pass
    /// 3·RMS/√used; the bench passes 0 and reports the bias as measured).
    pub fn meets_target(&self, bias_slack_um: f64) -> bool {
        let used = self.share_used() >= USED_TARGET;
        let bias = self.bias_dx_um.abs() <= BIAS_TARGET_UM + bias_slack_um;
        match self.target {
            Target::Clean => used && bias && self.rms_dx_um <= CLEAN_RMS_TARGET_UM,
            Target::Noisy => {
                let crb = self.crb_dx_um.unwrap_or(0.0);
                used && bias && self.rms_dx_um <= CLEAN_RMS_TARGET_UM + 2.0 * crb
            }
            Target::Combined => used && self.rms_dx_um <= COMBINED_RMS_TARGET_UM,
            Target::Stress => used,
        }
    }

    /// The sampling error allowance of the bias: 3·RMS/√used [µm].
    pub fn bias_sampling_slack_um(&self) -> f64 {
        3.0 * self.rms_dx_um / (self.used.max(1) as f64).sqrt()
    }
}

/// The base scene of the matrix: the study crop of the accuracy sweeps
/// ([`study_template`]: P1 200 DN, P4 90 DN peaks at 8 bits, 2 DN read
/// noise + shot noise, P2, P3 and two strays).
pub fn base_scene() -> RenderSpec {
    study_template()
}

/// Peak of the dim P4 of the `dim P4` group [DN at 8 bits] (the traced
/// frames' P4 is ≈ 12–20 DN over the background).
pub const DIM_P4_DN: f64 = 25.0;

/// A bright stray reflection (250 DN, σ 1.5 px) 9 px outside the P1 ring
/// between two LEDs (105° from the first), and a dim one (15 DN, σ 2 px)
/// 8 px inside P4's ring (75° from its first LED), placed by the rings of
/// an already placed spec.
pub fn add_strays_beside_pattern(s: &mut RenderSpec) {
    let a = (s.p1.start_angle_deg + 105.0).to_radians();
    let r = s.p1.radius_px + 9.0;
    s.strays.push(Stray {
        x_px: s.p1.center_x_px + r * a.cos(),
        y_px: s.p1.center_y_px + r * a.sin(),
        amplitude_dn: 250.0,
        sigma_px: 1.5,
    });
    let b = (s.p4.start_angle_deg + 75.0).to_radians();
    let r4 = s.p4.radius_px - 8.0;
    s.strays.push(Stray {
        x_px: s.p4.center_x_px + r4 * b.cos(),
        y_px: s.p4.center_y_px + r4 * b.sin(),
        amplitude_dn: 15.0,
        sigma_px: 2.0,
    });
}

/// The standard matrix.
pub fn standard_conditions() -> Vec<Condition> {
    let base = base_scene();
    let cell = |group, label: &str, bits, container, spec: RenderSpec, target| Condition {
        group,
        label: label.to_string(),
        bits,
        container,
        spec,
        missing_every: None,
        strays_by_pattern: false,
        target,
    };
    let mut out = Vec::new();
    let depth_cells: [(u8, &[Container]); 5] = [
        (
            8,
            &[
                Container::Png8,
                Container::Png16,
                Container::Tiff,
                Container::Mraw,
            ],
        ),
        (10, &[Container::Png16, Container::Tiff]),
        (
            12,
            &[
                Container::Png16,
                Container::Png16Msb,
                Container::Tiff,
                Container::Mraw,
            ],
        ),
        (14, &[Container::Png16, Container::Tiff]),
        (16, &[Container::Png16, Container::Tiff, Container::Mraw]),
    ];
    for (bits, containers) in depth_cells {
        for &c in containers {
            let label = format!("{bits}-bit data, {}", c.name());
            out.push(cell(
                "bit depth × container",
                &label,
                bits,
                c,
                base.clone(),
                Target::Clean,
            ));
        }
    }
    // The other groups: 12-bit data in 16-bit PNGs (depth inferred).
    let (bits, png) = (12, Container::Png16);
    for noise in [0.0, 1.0, 2.0, 4.0, 8.0] {
        let mut s = base.clone();
        s.read_noise_dn = noise;
        let target = if noise <= base.read_noise_dn {
            Target::Clean
        } else {
            Target::Noisy
        };
        let label = format!("read noise {noise} DN (8-bit scale) + shot");
        out.push(cell("noise", &label, bits, png, s, target));
    }
    let shapes = [
        ("Gaussian σ 2 px", SpotShape::Gaussian { sigma_px: 2.0 }),
        (
            "ring (doughnut) r 2–4 px",
            SpotShape::Annulus {
                r_inner_px: 2.0,
                r_outer_px: 4.0,
            },
        ),
        (
            "defocused disc r 4 px",
            SpotShape::TopHat { radius_px: 4.0 },
        ),
    ];
    for (name, shape) in shapes {
        let mut s = base.clone();
        s.p1.shape = shape;
        s.p4.shape = shape;
        out.push(cell("spot shape", name, bits, png, s, Target::Clean));
    }
    for factor in [2.0, 6.0] {
        let mut s = base.clone();
        s.p1.amplitude_dn = factor * 255.0;
        let label = format!("P1 peak {factor}× full scale");
        out.push(cell("P1 saturation", &label, bits, png, s, Target::Clean));
    }
    let mut s = base.clone();
    s.p3_factor = 0.3;
    s.p2_factor = 0.2;
    out.push(cell(
        "clutter",
        "large P3-like blobs 0.3, P2 0.2",
        bits,
        png,
        s,
        Target::Clean,
    ));
    let mut c = cell(
        "clutter",
        "bright stray beside P1, dim stray inside P4",
        bits,
        png,
        base.clone(),
        Target::Clean,
    );
    c.strays_by_pattern = true;
    out.push(c);
    for (led, name) in [(0, "an end LED"), (3, "the middle LED")] {
        let mut c = cell(
            "intermittent LED",
            &format!("{name} off in every 3rd frame"),
            bits,
            png,
            base.clone(),
            Target::Clean,
        );
        c.missing_every = Some((3, led));
        out.push(c);
    }
    for (mx, my) in [(2.0, 0.0), (5.0, 1.0)] {
        let mut s = base.clone();
        s.motion_px = (mx, my);
        let label = format!("motion blur ({mx}, {my}) px in the exposure");
        out.push(cell("motion blur", &label, bits, png, s, Target::Clean));
    }
    for v in [0.3, 0.6] {
        let mut s = base.clone();
        s.vignetting = v;
        let label = format!("vignetting {v} at the corners");
        out.push(cell("vignetting", &label, bits, png, s, Target::Clean));
    }
    for (noise, label) in [
        (0.0, "P4 25 DN, no read noise (P2's end spots cross P4's)"),
        (2.0, "P4 25 DN, 2 DN read noise"),
    ] {
        let mut s = base.clone();
        s.p4.amplitude_dn = DIM_P4_DN;
        s.read_noise_dn = noise;
        out.push(cell("dim P4", label, bits, png, s, Target::Stress));
    }
    let mut s = base.clone();
    s.read_noise_dn = 4.0;
    s.p1.shape = SpotShape::Annulus {
        r_inner_px: 2.0,
        r_outer_px: 4.0,
    };
    s.p4.shape = s.p1.shape;
    s.p1.amplitude_dn = 2.0 * 255.0;
    s.p3_factor = 0.3;
    s.p2_factor = 0.2;
    s.motion_px = (3.0, 1.0);
    s.vignetting = 0.4;
    let mut c = cell(
        "combined",
        "all at once: 4 DN noise, rings, P1 2× full scale, clutter, strays, LED off every 3rd, motion 3 px, vignetting 0.4",
        bits,
        png,
        s,
        Target::Combined,
    );
    c.missing_every = Some((3, 0));
    c.strays_by_pattern = true;
    out.push(c);
    out
}

/// The spec of frame `k` of a cell (placed, strays set, LED removed) at
/// the cell's depth.
pub fn frame_spec(c: &Condition, seed: u64, k: usize) -> RenderSpec {
    let (mut s, _) = random_placement(&c.spec, seed, k);
    if c.strays_by_pattern {
        add_strays_beside_pattern(&mut s);
    }
    s.p1.missing.clear();
    s.p4.missing.clear();
    if let Some((every, led)) = c.missing_every
        && k.is_multiple_of(every.max(1))
    {
        s.p1.missing.push(led);
        s.p4.missing.push(led);
    }
    s.at_bit_depth(c.bits)
}

fn widen(f: &Frame, shift: u32) -> Vec<u16> {
    match &f.pixels {
        Pixels::U8(d) => d.iter().map(|&v| (v as u16) << shift).collect(),
        Pixels::U16(d) => d.iter().map(|&v| v << shift).collect(),
    }
}

/// Write `frames` (of `bits` significant bits) to `dir` in `container`;
/// the path to open.
pub fn write_container(
    dir: &Path,
    frames: &[Frame],
    bits: u8,
    container: Container,
) -> Result<std::path::PathBuf> {
    let io = |e: String| ImagingError::io(dir, std::io::Error::other(e));
    let first = frames
        .first()
        .ok_or(ImagingError::Empty { path: dir.into() })?;
    let (w, h) = (first.width_px, first.height_px);
    match container {
        Container::Png8 | Container::Png16 | Container::Png16Msb => {
            for (k, f) in frames.iter().enumerate() {
                let path = dir.join(format!("frame{k:04}.png"));
                match (container, &f.pixels) {
                    (Container::Png8, Pixels::U8(d)) => image::GrayImage::from_raw(w, h, d.clone())
                        .ok_or_else(|| io("frame size".into()))?
                        .save(&path),
                    (Container::Png8, _) => {
                        return Err(ImagingError::InvalidParameter {
                            field: "container",
                            message: format!("{bits}-bit data do not fit an 8-bit PNG"),
                        });
                    }
                    _ => {
                        let shift = if container == Container::Png16Msb {
                            16 - bits as u32
                        } else {
                            0
                        };
                        image::ImageBuffer::<image::Luma<u16>, _>::from_raw(w, h, widen(f, shift))
                            .ok_or_else(|| io("frame size".into()))?
                            .save(&path)
                    }
                }
                .map_err(|e| io(format!("{}: {e}", path.display())))?;
            }
            Ok(dir.to_path_buf())
        }
        Container::Tiff => {
            let path = dir.join("frames.tif");
            write_tiff_stack(&path, frames)?;
            Ok(path)
        }
        Container::Mraw => {
            let mut wr = MrawWriter::create(&dir.join("rec"), w, h, bits, 640.0, HeaderKind::Cih)?;
            for f in frames {
                wr.write_frame(f)?;
            }
            Ok(wr.finish()?.1)
        }
    }
}

/// Run one cell over `frames` frames, in a fresh folder under `work_dir`.
pub fn run_condition(
    c: &Condition,
    frames: usize,
    seed: u64,
    mm_per_px: f64,
    work_dir: &Path,
) -> Result<MatrixRow> {
    let rendered: Vec<(Frame, RenderTruth)> = (0..frames)
        .into_par_iter()
        .map(|k| render(&frame_spec(c, seed, k), k))
        .collect();
    let (imgs, truths): (Vec<Frame>, Vec<RenderTruth>) = rendered.into_iter().unzip();
    std::fs::create_dir_all(work_dir).map_err(|e| ImagingError::io(work_dir, e))?;
    let path = write_container(work_dir, &imgs, c.bits, c.container)?;
    drop(imgs);
    let mut src = open_video(&path, &MetadataOverrides::default())?;
    let dets = analyze_source(
        src.as_mut(),
        &AnalyzeOptions::default(),
        &mut |_, _| {},
        None,
    );
    let um = mm_per_px * 1e3;
    let (mut dx, mut p1) = (Vec::new(), Vec::new());
    for (d, t) in dets.iter().zip(&truths) {
        if let (Some(v), Some(r)) = (d.dx_px, &d.p1) {
            dx.push((v - t.dx_px) * um);
            p1.push((r.center_x_px - t.p1_x_px) * um);
        }
    }
    let stats = |v: &[f64]| {
        let n = v.len().max(1) as f64;
        let rms = (v.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
        let bias = v.iter().sum::<f64>() / n;
        if v.is_empty() {
            (f64::NAN, f64::NAN)
        } else {
            (rms, bias)
        }
    };
    let (rms_dx_um, bias_dx_um) = stats(&dx);
    let (rms_p1_um, bias_p1_um) = stats(&p1);
    Ok(MatrixRow {
        group: c.group.to_string(),
        label: c.label.clone(),
        bits: c.bits,
        container: c.container,
        frames,
        used: dx.len(),
        rms_dx_um,
        bias_dx_um,
        rms_p1_um,
        bias_p1_um,
        crb_dx_um: dx_crb_px(&frame_spec(c, seed, 1)).map(|v| v * um),
        rejections: OutcomeCounts::of(&dets),
        target: c.target,
    })
}

/// Run every cell of `conditions` (each in its own folder under
/// `work_dir`, removed afterwards).
pub fn run_matrix(
    conditions: &[Condition],
    frames: usize,
    seed: u64,
    mm_per_px: f64,
    work_dir: &Path,
) -> Result<Vec<MatrixRow>> {
    let mut rows = Vec::with_capacity(conditions.len());
    for (i, c) in conditions.iter().enumerate() {
        let dir = work_dir.join(format!("cell{i:02}"));
        let _ = std::fs::remove_dir_all(&dir);
        let row = run_condition(c, frames, seed, mm_per_px, &dir);
        let _ = std::fs::remove_dir_all(&dir);
        rows.push(row?);
    }
    Ok(rows)
}
