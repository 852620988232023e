//! The Purkinje pattern of one pose: every LED's spot for P1..P4, the circle
//! through each image's spots and the signal Δx = x(P4 centre) − x(P1 centre).
//!
//! Spots are solved with [`find_spot`]. The start for each LED comes from a
//! linear model of the path at an anchor aim (the world x of the corneal apex):
//! `q₀ = q_a + J_a⁻¹ (L − h(q_a))` (within ≈ 20 µm for the default scene: the
//! ring's radius is off by the path's aberration), corrected from the
//! previous LED's solution by the rotation between the two LEDs
//! (see `start_for`), which brings most starts within ≈ 1 µm.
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

/// The linear model of one image's path at the anchor aim `q_a`:
/// `h(q) ≈ h_a + J_a (q − q_a)`.
#[derive(Clone, Copy, Debug)]
struct Anchor {
    q: [f64; 2],
    h: [f64; 2],
    j: [[f64; 2]; 2],
}

/// Complex quotient `a / b` of plane vectors read as complex numbers.
#[inline]
fn complex_div(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let den = b[0] * b[0] + b[1] * b[1];
    [
        (a[0] * b[0] + a[1] * b[1]) / den,
        (a[1] * b[0] - a[0] * b[1]) / den,
    ]
}

/// Complex product `a · b`.
#[inline]
fn complex_mul(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// `R J Rᵀ` for the rotation `R` by the angle of the complex number `m`.
fn rotate_jacobian(j: &[[f64; 2]; 2], m: [f64; 2]) -> [[f64; 2]; 2] {
    let norm = m[0].hypot(m[1]);
    let (c, s) = (m[0] / norm, m[1] / norm);
    let r = [[c, -s], [s, c]];
    let mut rj = [[0.0; 2]; 2];
    for (row, r_row) in rj.iter_mut().zip(&r) {
        for (k, v) in row.iter_mut().enumerate() {
            *v = r_row[0] * j[0][k] + r_row[1] * j[1][k];
        }
    }
    let mut out = [[0.0; 2]; 2];
    for (row, rj_row) in out.iter_mut().zip(&rj) {
        for (k, v) in row.iter_mut().enumerate() {
            *v = rj_row[0] * r[k][0] + rj_row[1] * r[k][1];
        }
    }
    out
}

/// Start of the search for the LED at `target`: the anchor's linear model,
/// corrected by the previous solved LED's departure from that model turned
/// through the angle between the two LEDs as seen from `h_a`, with the
/// previous Jacobian turned the same way.
///
/// The departure is mostly the path's rotationally symmetric aberration (the
/// linear model misses the ring radius by ≈ 2 %, 20 µm), and a rotation about
/// the axis carries a solution `q` with Jacobian `J` of a symmetric eye to
/// `R q` with `R J Rᵀ`. This cuts the start error to ≈ 1 µm for P1/P2 and a
/// few µm for the tilted or decentred lens images, and the Jacobian error to
/// ≈ 1 %, so most spots converge in two steps.
fn start_for(
    anchor: &Anchor,
    target: [f64; 2],
    previous: Option<(&SpotSolution, [f64; 2], [f64; 2])>,
) -> Option<([f64; 2], [[f64; 2]; 2])> {
    let d = solve2(
        &anchor.j,
        [target[0] - anchor.h[0], target[1] - anchor.h[1]],
    )?;
    let linear = [anchor.q[0] + d[0], anchor.q[1] + d[1]];
    let Some((prev, prev_target, prev_error)) = previous else {
        return Some((linear, anchor.j));
    };
    let m = complex_div(
        [target[0] - anchor.h[0], target[1] - anchor.h[1]],
        [prev_target[0] - anchor.h[0], prev_target[1] - anchor.h[1]],
    );
    if !(m[0].is_finite() && m[1].is_finite()) || m == [0.0, 0.0] {
        return Some((linear, anchor.j));
    }
    let c = complex_mul(m, prev_error);
    Some((
        [linear[0] + c[0], linear[1] + c[1]],
        rotate_jacobian(&prev.jacobian, m),
    ))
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
            jacobian(eye, image, plane_y, anchor_q, h, params.fd_step_m).map(|j| Anchor {
                q: anchor_q,
                h,
                j,
            })
        });
    let mut spots: Vec<SpotSolution> = Vec::with_capacity(rx.leds_m.len());
    let mut missing = Vec::new();
    // The last solved LED: its target and its departure from the linear model.
    let mut previous: Option<([f64; 2], [f64; 2])> = None;
    for (led, pos) in rx.leds_m.iter().enumerate() {
        let target = [pos[0], pos[2]];
        let prev = previous.and_then(|(t, e)| spots.last().map(|s| (s, t, e)));
        let start = anchor.and_then(|a| start_for(&a, target, prev));
        let (guess, j_guess) = match start {
            Some((q, j)) => (q, Some(j)),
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
            Ok(s) => {
                previous = anchor
                    .and_then(|a| start_for(&a, target, None))
                    .map(|(linear, _)| {
                        (
                            target,
                            [s.position_m[0] - linear[0], s.position_m[1] - linear[1]],
                        )
                    });
                spots.push(s);
            }
            Err(e) => {
                previous = None;
                missing.push((led, e.to_string()));
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn rotating_a_jacobian_by_a_quarter_turn_swaps_its_axes() {
        let j = [[2.0, 0.5], [-0.25, 3.0]];
        let r = rotate_jacobian(&j, [0.0, 5.0]); // 90°, any length
        // R = [[0, −1], [1, 0]]: R J Rᵀ = [[j11, −j10], [−j01, j00]].
        let want = [[3.0, 0.25], [-0.5, 2.0]];
        for (a, b) in r.iter().flatten().zip(want.iter().flatten()) {
            assert!((a - b).abs() < 1e-15, "{r:?}");
        }
        let m = complex_div([1.0, 2.0], [3.0, -1.0]);
        let back = complex_mul(m, [3.0, -1.0]);
        assert!((back[0] - 1.0).abs() < 1e-15 && (back[1] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn starts_from_the_previous_led_land_within_2_um_on_a_centred_eye() {
        // Centred eye: rotationally symmetric, so the rotated correction is
        // exact up to the solver's tolerance (the plain linear model is
        // ≈ 20 µm off); with a tilted and decentred lens it stays within a
        // few µm (the bench pose below, P4).
        let rx = Prescription::from_scene(&Scene::porcine_default()).unwrap();
        let params = SolverParams::default();
        for (pose, image, bound_m) in [
            (EyePose::default(), PurkinjeImage::P1, 1e-9),
            (EyePose::default(), PurkinjeImage::P4, 1e-9),
            (
                EyePose::from_deg_mm(3.0, -0.6, 0.5),
                PurkinjeImage::P1,
                2e-6,
            ),
            (
                EyePose::from_deg_mm(3.0, -0.6, 0.5),
                PurkinjeImage::P4,
                10e-6,
            ),
        ] {
            let eye = PlacedEye::new(&rx, &pose);
            let p = trace_image(&rx, &eye, image, &params);
            assert_eq!(p.spots.len(), rx.leds_m.len());
            let apex =
                eye.world_from_eye
                    .apply(&nalgebra::Vector3::new(0.0, rx.cornea_apex_y_m, 0.0));
            let q = [apex.x, 0.0];
            let (h, _) = plane_hit(&eye, image, rx.led_plane_y_m, q).unwrap();
            let j = jacobian(&eye, image, rx.led_plane_y_m, q, h, params.fd_step_m).unwrap();
            let anchor = Anchor { q, h, j };
            let xz = |led: usize| [rx.leds_m[led][0], rx.leds_m[led][2]];
            let mut linear_worst: f64 = 0.0;
            for pair in p.spots.windows(2) {
                let (prev, s) = (&pair[0], &pair[1]);
                let (linear, _) = start_for(&anchor, xz(prev.led), None).unwrap();
                let e = [
                    prev.position_m[0] - linear[0],
                    prev.position_m[1] - linear[1],
                ];
                let (start, _) =
                    start_for(&anchor, xz(s.led), Some((prev, xz(prev.led), e))).unwrap();
                let err = (start[0] - s.position_m[0]).hypot(start[1] - s.position_m[1]);
                assert!(
                    err < bound_m,
                    "{pose:?} {image:?} LED {}: start {err:e} m off",
                    s.led
                );
                let (lin, _) = start_for(&anchor, xz(s.led), None).unwrap();
                linear_worst =
                    linear_worst.max((lin[0] - s.position_m[0]).hypot(lin[1] - s.position_m[1]));
            }
            // The correction matters: the bare linear model is much worse.
            assert!(linear_worst > 5e-6, "{image:?}: {linear_worst:e}");
        }
    }

    #[test]
    fn spot_throughputs_equal_a_separate_fresnel_trace_of_the_converged_ray() {
        let rx = Prescription::from_scene(&Scene::porcine_default()).unwrap();
        let pose = EyePose::from_deg_mm(-2.0, 0.4, -1.0);
        let pattern = trace_pattern(&rx, &pose, &PurkinjeImage::ALL, &SolverParams::default());
        let eye = PlacedEye::new(&rx, &pose);
        for p in &pattern.images {
            assert_eq!(p.spots.len(), 7, "{:?}: {:?}", p.image, p.missing);
            for s in &p.spots {
                let ray = eye.camera_ray(s.position_m[0], s.position_m[1]);
                let t = eye.trace(p.image, &ray, None).unwrap();
                assert_eq!(t.throughput, s.throughput, "{:?} LED {}", p.image, s.led);
                assert!(s.throughput > 0.0 && s.throughput < 0.05);
            }
        }
    }
}
