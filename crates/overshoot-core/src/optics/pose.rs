//! Poses: the lens inside the globe, and the globe in front of the camera.
//!
//! All rotations are about the vertical axis z (out of the 2D section),
//! counter-clockwise positive when seen from above (+z), i.e. a positive angle
//! turns +y (the optical axis) towards −x.
//!
//! ```text
//! eye_from_lens:   p_eye   = P + Rz(tilt) (p_lens − P) + (dec, 0, 0)     P = pivot (0, y_pivot, 0)
//! world_from_eye:  p_world = C + Rz(globe) (p_eye − C)                   C = rotation centre
//! ```
//!
//! The lens frame is the eye frame of the unmoved lens. The world frame is the
//! camera's: +y towards the camera along its axis, +x to its right; at
//! `globe = 0` it coincides with the eye frame. Decentration is along the eye's
//! +x (it turns with the globe).

use super::conic::Vec3;
use serde::{Deserialize, Serialize};

/// Lens tilt about the pivot and decentration along the eye's x.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LensPose {
    pub tilt_rad: f64,
    pub decentration_m: f64,
}

/// The full pose: lens within the eye and globe relative to the camera.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EyePose {
    pub lens: LensPose,
    /// Globe rotation about the rotation centre (CCW about +z), rad.
    pub globe_rad: f64,
}

impl EyePose {
    /// A pose from the units users type: degrees and millimetres.
    pub fn from_deg_mm(tilt_deg: f64, decentration_mm: f64, globe_deg: f64) -> EyePose {
        EyePose {
            lens: LensPose {
                tilt_rad: tilt_deg.to_radians(),
                decentration_m: decentration_mm * 1e-3,
            },
            globe_rad: globe_deg.to_radians(),
        }
    }
}

/// Globe angle relative to the camera while the stage has turned the eye by
/// `rotation_rad` of a total `total_rad` (CCW about +z): the eye faces the
/// camera at the end of the rotation, so `globe = rotation − total`
/// (−90° at the start of the study's rotation, 0 when it stops).
pub fn globe_rad_during_rotation(rotation_rad: f64, total_rad: f64) -> f64 {
    rotation_rad - total_rad
}

/// A rigid motion of the plane z = const: rotation about z through `center`, then a shift.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarRigid {
    pub cos: f64,
    pub sin: f64,
    pub center: Vec3,
    pub shift: Vec3,
}

impl PlanarRigid {
    pub fn rotation_about(center: Vec3, angle_rad: f64) -> Self {
        Self {
            cos: angle_rad.cos(),
            sin: angle_rad.sin(),
            center,
            shift: Vec3::zeros(),
        }
    }

    #[inline]
    pub fn rotate_vector(&self, v: &Vec3) -> Vec3 {
        Vec3::new(
            self.cos * v.x - self.sin * v.y,
            self.sin * v.x + self.cos * v.y,
            v.z,
        )
    }

    #[inline]
    pub fn apply(&self, p: &Vec3) -> Vec3 {
        self.center + self.rotate_vector(&(p - self.center)) + self.shift
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_globe_faces_the_camera_when_the_rotation_ends() {
        let total = 90f64.to_radians();
        assert_eq!(globe_rad_during_rotation(total, total), 0.0);
        assert!((globe_rad_during_rotation(0.0, total) + total).abs() < 1e-15);
    }

    #[test]
    fn positive_angles_turn_the_axis_towards_minus_x() {
        let r = PlanarRigid::rotation_about(Vec3::zeros(), 10f64.to_radians());
        let v = r.rotate_vector(&Vec3::new(0.0, 1.0, 0.0));
        assert!(v.x < 0.0 && (v.x + 10f64.to_radians().sin()).abs() < 1e-15);
        let p = PlanarRigid::rotation_about(Vec3::new(0.0, 1.0, 0.0), 0.3);
        assert!((p.apply(&Vec3::new(0.0, 1.0, 5.0)) - Vec3::new(0.0, 1.0, 5.0)).norm() < 1e-15);
    }
}
