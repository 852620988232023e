//! [`Motion`]: what the optics needs of a run — lens pose and globe angle
//! over time — and the one conversion from the solver's output to it.
//!
//! The solver's `LensPose::dec_mm` is measured along the optical axis
//! turned by +90° (the eye's −x); the optics and everything after it use
//! the decentration along the eye's **+x** (`LensPose::dec_plus_x_mm`).
//! The globe angle relative to the camera is `θ(t) − Θ` with θ the
//! rotation actually fed to the solver and Θ the nominal target angle, so
//! it reads −Θ at the start and 0 once the eye faces the camera.

use serde::Serialize;

use crate::fsi::output::LensPose;
use crate::fsi::{FsiOutput, RotationProfile};
use crate::optics::EyePose;

use super::error::ModelError;

/// Lens pose and globe angle at increasing times (the motion clock: t = 0
/// at the start of the rotation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Motion {
    pub times_s: Vec<f64>,
    /// Decentration of the lens along the eye's +x, mm.
    pub dec_mm: Vec<f64>,
    /// Lens tilt about the pivot (CCW about +z), degrees.
    pub tilt_deg: Vec<f64>,
    /// Globe angle relative to the camera, degrees (0 = facing it).
    pub globe_deg: Vec<f64>,
    /// When the stage reaches its target (end of the nominal deceleration), s.
    pub t_stop_s: f64,
    /// Where the motion came from ("fsi coarse", "given", ...).
    pub source: String,
}

impl Motion {
    /// The motion of a run's lens-pose history. `rotation` is the profile
    /// the solver was fed, `target_rad` the nominal total angle Θ and
    /// `t_stop_s` the nominal stop (see the module doc).
    pub fn from_output(
        output: &FsiOutput,
        rotation: &RotationProfile,
        target_rad: f64,
        t_stop_s: f64,
        source: String,
    ) -> Result<Self, ModelError> {
        let poses = &output.lens_pose;
        if poses.len() < 2 {
            return Err(ModelError::NoLensPose);
        }
        let motion = Motion {
            times_s: poses.iter().map(|p| p.t_s).collect(),
            dec_mm: poses.iter().map(|p| p.dec_plus_x_mm()).collect(),
            tilt_deg: poses.iter().map(|p| p.tilt_deg).collect(),
            globe_deg: rotation
                .angles_at(&poses.iter().map(|p| p.t_s).collect::<Vec<_>>())
                .into_iter()
                .map(|a| (a - target_rad).to_degrees())
                .collect(),
            t_stop_s,
            source,
        };
        motion.validate()?;
        Ok(motion)
    }

    /// Check lengths, finiteness and increasing times.
    pub fn validate(&self) -> Result<(), ModelError> {
        let n = self.times_s.len();
        if n < 2 || [self.dec_mm.len(), self.tilt_deg.len(), self.globe_deg.len()] != [n; 3] {
            return Err(ModelError::BadMotion(format!(
                "need at least 2 samples and equal column lengths, got t {n}, dec {}, tilt {}, globe {}",
                self.dec_mm.len(),
                self.tilt_deg.len(),
                self.globe_deg.len()
            )));
        }
        for i in 0..n {
            let row = [
                self.times_s[i],
                self.dec_mm[i],
                self.tilt_deg[i],
                self.globe_deg[i],
            ];
            if row.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::BadMotion(format!(
                    "sample {i} is not finite: {row:?}"
                )));
            }
            if i > 0 && self.times_s[i] <= self.times_s[i - 1] {
                return Err(ModelError::BadMotion(format!(
                    "time of sample {i} ({} s) does not increase",
                    self.times_s[i]
                )));
            }
        }
        Ok(())
    }

    /// The motion as the solver's lens-pose history (decentration back to
    /// the solver's sense, `LensPose::dec_mm = −dec_plus_x`; no axial part),
    /// e.g. for `study::history_deviation`.
    pub fn lens_poses(&self) -> Vec<LensPose> {
        self.times_s
            .iter()
            .zip(self.dec_mm.iter().zip(&self.tilt_deg))
            .map(|(&t_s, (&dec_plus_x_mm, &tilt_deg))| LensPose {
                t_s,
                dec_mm: -dec_plus_x_mm,
                axial_mm: 0.0,
                tilt_deg,
            })
            .collect()
    }

    /// The optics' pose of sample `i`.
    pub fn pose(&self, i: usize) -> EyePose {
        EyePose::from_deg_mm(self.tilt_deg[i], self.dec_mm[i], self.globe_deg[i])
    }

    /// The pose at time `t_s`, linearly interpolated between samples
    /// (clamped to the first and last).
    pub fn pose_at(&self, t_s: f64) -> EyePose {
        let k = self.times_s.partition_point(|&s| s < t_s);
        let n = self.times_s.len();
        if k == 0 {
            return self.pose(0);
        }
        if k >= n {
            return self.pose(n - 1);
        }
        let (t0, t1) = (self.times_s[k - 1], self.times_s[k]);
        let a = (t_s - t0) / (t1 - t0);
        let mix = |v: &[f64]| v[k - 1] * (1.0 - a) + v[k] * a;
        EyePose::from_deg_mm(mix(&self.tilt_deg), mix(&self.dec_mm), mix(&self.globe_deg))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> Motion {
        Motion {
            times_s: vec![0.0, 1.0, 2.0],
            dec_mm: vec![0.0, 1.0, 3.0],
            tilt_deg: vec![0.0, -2.0, -2.0],
            globe_deg: vec![-90.0, -45.0, 0.0],
            t_stop_s: 2.0,
            source: "given".into(),
        }
    }

    #[test]
    fn pose_at_interpolates_between_samples_and_clamps_outside() {
        let m = line();
        let p = m.pose_at(1.5);
        assert!((p.lens.decentration_m * 1e3 - 2.0).abs() < 1e-12);
        assert!((p.lens.tilt_rad.to_degrees() + 2.0).abs() < 1e-12);
        assert!((p.globe_rad.to_degrees() + 22.5).abs() < 1e-12);
        assert_eq!(m.pose_at(-1.0), m.pose(0));
        assert_eq!(m.pose_at(5.0), m.pose(2));
    }

    #[test]
    fn validate_names_the_bad_sample() {
        let mut m = line();
        m.times_s[2] = 0.5;
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains("sample 2"), "{e}");
        m.times_s[2] = 2.0;
        m.tilt_deg[1] = f64::NAN;
        assert!(m.validate().unwrap_err().to_string().contains("sample 1"));
    }
}
