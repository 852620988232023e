//! The plane of the study's eq. 4 and the globe-rotation sensitivity.
//!
//! A grid of lens poses (tilt × decentration, globe fixed) is traced exactly and
//! `Δx = c0 + c_tilt·tilt + c_dec·dec` (Δx and dec in mm, tilt in degrees) is
//! fitted by linear least squares; `r2 = 1 − SS_res/SS_tot` and the worst
//! absolute residual say how planar the exact response is.
//!
//! Globe sensitivity: the slopes d x(P1 centre)/dG and dΔx/dG (mm per degree)
//! from a least-squares line over globe angles `−span…span` with the lens centred.

use super::error::OpticsError;
use super::pattern::trace_pattern;
use super::pose::EyePose;
use super::prescription::Prescription;
use super::solve::SolverParams;
use super::trace::PurkinjeImage;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// The sweep grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlaneSweep {
    pub tilt_min_deg: f64,
    pub tilt_max_deg: f64,
    pub tilt_steps: usize,
    pub dec_min_mm: f64,
    pub dec_max_mm: f64,
    pub dec_steps: usize,
    /// Globe angle held during the sweep, degrees.
    pub globe_deg: f64,
}

impl Default for PlaneSweep {
    /// The study's ranges: tilt −4…4° and decentration −1…1 mm, 9 × 9 poses.
    fn default() -> Self {
        Self {
            tilt_min_deg: -4.0,
            tilt_max_deg: 4.0,
            tilt_steps: 9,
            dec_min_mm: -1.0,
            dec_max_mm: 1.0,
            dec_steps: 9,
            globe_deg: 0.0,
        }
    }
}

/// One traced pose of the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlaneSample {
    pub tilt_deg: f64,
    pub dec_mm: f64,
    pub dx_mm: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlaneFit {
    pub c0_mm: f64,
    pub c_tilt_mm_per_deg: f64,
    /// mm of Δx per mm of decentration.
    pub c_dec: f64,
    pub r2: f64,
    /// Largest |Δx − plane| over the grid, mm.
    pub worst_residual_mm: f64,
    pub samples: Vec<PlaneSample>,
}

fn grid(min: f64, max: f64, steps: usize) -> Vec<f64> {
    match steps {
        0 => vec![],
        1 => vec![0.5 * (min + max)],
        n => (0..n)
            .map(|i| min + (max - min) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// Least-squares plane through the samples.
pub fn fit_plane(samples: Vec<PlaneSample>) -> Result<PlaneFit, OpticsError> {
    if samples.len() < 4 {
        return Err(OpticsError::TooFewPoses(samples.len()));
    }
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    for s in &samples {
        let row = Vector3::new(1.0, s.tilt_deg, s.dec_mm);
        ata += row * row.transpose();
        atb += row * s.dx_mm;
    }
    let c = ata
        .lu()
        .solve(&atb)
        .ok_or(OpticsError::TooFewPoses(samples.len()))?;
    let mean = samples.iter().map(|s| s.dx_mm).sum::<f64>() / samples.len() as f64;
    let (mut ss_res, mut ss_tot, mut worst) = (0.0, 0.0, 0.0f64);
    for s in &samples {
        let e = s.dx_mm - (c[0] + c[1] * s.tilt_deg + c[2] * s.dec_mm);
        ss_res += e * e;
        ss_tot += (s.dx_mm - mean).powi(2);
        worst = worst.max(e.abs());
    }
    Ok(PlaneFit {
        c0_mm: c[0],
        c_tilt_mm_per_deg: c[1],
        c_dec: c[2],
        r2: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            1.0
        },
        worst_residual_mm: worst,
        samples,
    })
}

/// Trace the sweep exactly and fit the plane. Poses whose P1 or P4 circle
/// cannot be fitted are left out (the fit needs at least 4).
pub fn sweep_plane(
    rx: &Prescription,
    sweep: &PlaneSweep,
    params: &SolverParams,
) -> Result<PlaneFit, OpticsError> {
    let mut samples = Vec::new();
    for &tilt in &grid(sweep.tilt_min_deg, sweep.tilt_max_deg, sweep.tilt_steps) {
        for &dec in &grid(sweep.dec_min_mm, sweep.dec_max_mm, sweep.dec_steps) {
            let pose = EyePose::from_deg_mm(tilt, dec, sweep.globe_deg);
            let pattern = trace_pattern(rx, &pose, &[PurkinjeImage::P1, PurkinjeImage::P4], params);
            if let Ok(dx) = pattern.dx_p4_p1_m() {
                samples.push(PlaneSample {
                    tilt_deg: tilt,
                    dec_mm: dec,
                    dx_mm: dx * 1e3,
                });
            }
        }
    }
    fit_plane(samples)
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GlobeSensitivity {
    /// Slope of the P1 circle centre's x with globe angle, mm per degree.
    pub p1_mm_per_deg: f64,
    /// Slope of the P4 circle centre's x, mm per degree.
    pub p4_mm_per_deg: f64,
    /// Slope of Δx_P4−P1, mm per degree.
    pub dx_mm_per_deg: f64,
    /// The globe angles used: −span…span, degrees.
    pub span_deg: f64,
}

/// Globe-rotation sensitivity from a 5-point line fit over ±`span_deg`.
pub fn globe_sensitivity(
    rx: &Prescription,
    span_deg: f64,
    params: &SolverParams,
) -> Result<GlobeSensitivity, OpticsError> {
    let angles: Vec<f64> = (-2..=2).map(|i| span_deg * i as f64 / 2.0).collect();
    let mut p1 = Vec::new();
    let mut p4 = Vec::new();
    for &g in &angles {
        let pattern = trace_pattern(
            rx,
            &EyePose::from_deg_mm(0.0, 0.0, g),
            &[PurkinjeImage::P1, PurkinjeImage::P4],
            params,
        );
        p1.push(pattern.center_m(PurkinjeImage::P1)?[0] * 1e3);
        p4.push(pattern.center_m(PurkinjeImage::P4)?[0] * 1e3);
    }
    let slope = |ys: &[f64]| {
        let n = angles.len() as f64;
        let mx = angles.iter().sum::<f64>() / n;
        let my = ys.iter().sum::<f64>() / n;
        let sxy: f64 = angles
            .iter()
            .zip(ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum();
        let sxx: f64 = angles.iter().map(|x| (x - mx).powi(2)).sum();
        sxy / sxx
    };
    let dx: Vec<f64> = p4.iter().zip(&p1).map(|(a, b)| a - b).collect();
    Ok(GlobeSensitivity {
        p1_mm_per_deg: slope(&p1),
        p4_mm_per_deg: slope(&p4),
        dx_mm_per_deg: slope(&dx),
        span_deg,
    })
}
