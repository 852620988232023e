//! The simulated lens pose in the forms the app shows and hands on: the
//! solver's record (decentration and tilt of point D), the study's eq. 4
//! proxy of the Purkinje distance, and the optics' [`EyePose`].
//!
//! Sign conventions differ between the two core modules, so the conversion
//! lives here, in one place:
//!
//! - the FSI solver (`fsi::output::LensPose`) measures decentration along
//!   the optical axis turned by +90°; with the axis +y that is **−x** of the
//!   eye frame. Tilt is counter-clockwise about +z.
//! - the optics (`optics::pose`) decentres along **+x** of the eye and tilts
//!   counter-clockwise about +z, both about the pivot D; its globe angle is
//!   relative to the camera: `globe = θ(t) − θ_total` (−90° at the start of
//!   the study's rotation, 0 when it stops).
//!
//! So `EyePose.lens.decentration_m = −dec_mm·10⁻³` (the core's
//! `fsi::output::solver_dec_to_plus_x_mm`), `tilt_rad = tilt_deg`
//! in radians, `globe_rad = θ(t) − θ(t_stop)`.

use overshoot_core::fsi::RotationProfile;
use overshoot_core::fsi::output::solver_dec_to_plus_x_mm;
use overshoot_core::optics::{EyePose, LensPose};

/// The lens pose of one simulated frame, in the solver's convention.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimPose {
    pub t_s: f64,
    /// Decentration of D perpendicular to the optical axis (mm, the solver's
    /// sign: along the axis turned by +90°, i.e. −x of the eye).
    pub dec_mm: f64,
    /// Lens tilt (deg, counter-clockwise about +z).
    pub tilt_deg: f64,
    /// Globe rotation angle θ(t) from the start (deg).
    pub globe_angle_deg: f64,
}

/// The study's eq. 4: the plane fitted to the traced Purkinje distance,
/// `Δx_P4−P1 = −0.000112 + 0.01977·tilt − 1.097·dec` (mm, tilt in degrees,
/// dec in mm). Applied to the solver's `dec` by the same function that
/// `overshoot-cli simulate` uses for `dx_p4_p1_eq4_mm`, so the two agree.
pub use overshoot_core::study::porcine::eq4_dx_p4_p1_mm as eq4_proxy_dx_mm;

/// The globe's total rotation: θ at the end of the profile, or at `run_end_s`
/// for a profile that never stops (constant rotation) or stops later.
pub fn total_rotation_rad(profile: &RotationProfile, run_end_s: f64) -> f64 {
    let stop_s = profile.end_s();
    let at = if stop_s.is_finite() {
        stop_s
    } else {
        run_end_s
    };
    profile.angle_rad(at)
}

impl SimPose {
    /// This pose as the optics' [`EyePose`] (see the module doc for the signs);
    /// `total_rotation_rad` from [`total_rotation_rad`].
    pub fn to_eye_pose(&self, total_rotation_rad: f64) -> EyePose {
        EyePose {
            lens: LensPose {
                tilt_rad: self.tilt_deg.to_radians(),
                decentration_m: solver_dec_to_plus_x_mm(self.dec_mm) * 1e-3,
            },
            globe_rad: overshoot_core::optics::pose::globe_rad_during_rotation(
                self.globe_angle_deg.to_radians(),
                total_rotation_rad,
            ),
        }
    }

    /// The study's eq. 4 proxy at this pose (mm).
    pub fn eq4_dx_mm(&self) -> f64 {
        eq4_proxy_dx_mm(self.tilt_deg, self.dec_mm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eye_pose_flips_decentration_and_counts_the_globe_from_the_stop() {
        let total = total_rotation_rad(&RotationProfile::default(), 0.3);
        assert!(
            (total.to_degrees() - 90.0).abs() < 1e-6,
            "{}",
            total.to_degrees()
        );
        let pose = SimPose {
            t_s: 0.0,
            dec_mm: 0.02,
            tilt_deg: -0.5,
            globe_angle_deg: 30.0,
        };
        let eye = pose.to_eye_pose(total);
        assert!((eye.lens.decentration_m + 0.02e-3).abs() < 1e-15);
        assert!((eye.lens.tilt_rad - (-0.5f64).to_radians()).abs() < 1e-15);
        assert!((eye.globe_rad.to_degrees() + 60.0).abs() < 1e-9);
    }

    #[test]
    fn eq4_matches_the_study_coefficients() {
        assert_eq!(eq4_proxy_dx_mm(0.0, 0.0), -0.000112);
        assert!((eq4_proxy_dx_mm(1.0, 0.1) - (-0.000112 + 0.01977 - 0.1097)).abs() < 1e-15);
    }
}
