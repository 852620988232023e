//! The Purkinje pattern of one pose: every LED's spot for P1..P4, the circle
//! through each image's spots and the signal Δx = x(P4 centre) − x(P1 centre).
//!
//! Spots are solved with [`find_spot`]. The start for each LED comes from a
//! linear model of the path at an anchor aim (the world x of the corneal apex):
//! `q₀ = q_a + J_a⁻¹ (L − h(q_a))`, which is already within a few µm for the
//! default scene, so one or two iterations converge.
//!
//! Positions are world (x, z) at the eye in metres; Δx is positive when P4
//! lies to the camera's right (+x) of P1.

use super::circle::{Circle, fit_circle};
use super::error::OpticsError;
use super::pose::EyePose;
use super::prescription::Prescription;
use super::solve::{LedTarget, SolverParams, SpotSolution, find_spot, jacobian, plane_hit, solve2};
use super::trace::{PlacedEye, PurkinjeImage};
use serde::Serialize;

/// One image's spots and circle.
#[derive(Clone, Debug, Serialize)]
pub struct ImagePattern {
    pub image: PurkinjeImage,
    /// The spots that were found, by LED index.
    pub spots: Vec<SpotSolution>,
    /// LEDs whose spot was not found, with the reason.
    pub missing: Vec<(usize, String)>,
    /// Circle through the spot centres (None with fewer than 3 spots).
    pub circle: Option<Circle>,
}

/// All requested images of one pose.
#[derive(Clone, Debug, Serialize)]
pub struct PurkinjePattern {
    pub pose: EyePose,
    pub images: Vec<ImagePattern>,
}

impl PurkinjePattern {
    pub fn image(&self, image: PurkinjeImage) -> Option<&ImagePattern> {
        self.images.iter().find(|p| p.image == image)
    }

    /// Centre of the circle fitted to `image`'s spots, m.
    pub fn center_m(&self, image: PurkinjeImage) -> Result<[f64; 2], OpticsError> {
        let p = self
            .image(image)
            .ok_or(OpticsError::TooFewSpots { image, found: 0 })?;
        p.circle
            .map(|c| c.center_m)
            .ok_or(OpticsError::TooFewSpots {
                image,
                found: p.spots.len(),
            })
    }

    /// Δx_P4−P1 at the eye, m.
    pub fn dx_p4_p1_m(&self) -> Result<f64, OpticsError> {
        Ok(self.center_m(PurkinjeImage::P4)?[0] - self.center_m(PurkinjeImage::P1)?[0])
    }
}

/// Spots of every LED for one image of a placed eye.
pub fn trace_image(
    rx: &Prescription,
    eye: &PlacedEye,
    image: PurkinjeImage,
    params: &SolverParams,
) -> ImagePattern {
    let plane_y = rx.led_plane_y_m;
    let apex = eye
        .world_from_eye
        .apply(&nalgebra::Vector3::new(0.0, rx.cornea_apex_y_m, 0.0));
    let anchor_q = [apex.x, 0.0];
    let anchor = plane_hit(eye, image, plane_y, anchor_q)
        .ok()
        .and_then(|(h, _)| {
            jacobian(eye, image, plane_y, anchor_q, h, params.fd_step_m).map(|j| (h, j))
        });
    let mut spots = Vec::with_capacity(rx.leds_m.len());
    let mut missing = Vec::new();
    for (led, pos) in rx.leds_m.iter().enumerate() {
        let target = [pos[0], pos[2]];
        let (guess, j_guess) = match anchor {
            Some((h, j)) => match solve2(&j, [target[0] - h[0], target[1] - h[1]]) {
                Some(d) => ([anchor_q[0] + d[0], anchor_q[1] + d[1]], Some(j)),
                None => (anchor_q, None),
            },
            None => (anchor_q, None),
        };
        let led_target = LedTarget {
            led,
            xz_m: target,
            plane_y_m: plane_y,
        };
        let found = find_spot(eye, image, &led_target, guess, j_guess, params)
            .or_else(|_| find_spot(eye, image, &led_target, anchor_q, None, params));
        match found {
            Ok(s) => spots.push(s),
            Err(e) => missing.push((led, e.to_string())),
        }
    }
    let centres: Vec<[f64; 2]> = spots.iter().map(|s| s.position_m).collect();
    ImagePattern {
        image,
        circle: fit_circle(&centres),
        spots,
        missing,
    }
}

/// The pattern of `images` for `pose`.
pub fn trace_pattern(
    rx: &Prescription,
    pose: &EyePose,
    images: &[PurkinjeImage],
    params: &SolverParams,
) -> PurkinjePattern {
    let eye = PlacedEye::new(rx, pose);
    PurkinjePattern {
        pose: *pose,
        images: images
            .iter()
            .map(|&image| trace_image(rx, &eye, image, params))
            .collect(),
    }
}

/// Δx_P4−P1 (m) of one pose, tracing only P1 and P4.
pub fn dx_p4_p1_m(
    rx: &Prescription,
    pose: &EyePose,
    params: &SolverParams,
) -> Result<f64, OpticsError> {
    trace_pattern(rx, pose, &[PurkinjeImage::P1, PurkinjeImage::P4], params).dx_p4_p1_m()
}
