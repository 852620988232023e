//! Paraxial (first-order) Purkinje images: an independent check of the exact
//! tracer and the numbers to compare with other optical software.
//!
//! Rays are `(y, u)`: height and slope `dy/dt` with respect to the depth
//! coordinate `t = apex_y − y` (into the eye, origin at the corneal apex), for
//! either travel direction. With surface curvature `c` (sign as in the
//! prescription) the transfer matrices are
//!
//! ```text
//! translation by Δt:         y' = y + u Δt,                u' = u
//! refraction n → n':         y' = y,                       u' = (n u + (n − n') c y) / n'
//! reflection:                y' = y,                       u' = −u − 2 c y
//! ```
//!
//! (from the conservation of the tangential direction component to first order;
//! they do not depend on the direction of travel).
//!
//! - **Spot gain** `G`: a camera ray `(h, 0)` traced through the path and on to
//!   the LED plane `t = −L` arrives at height `G h`, so an LED at height `ρ`
//!   forms its spot at `ρ / G`. For P1 (a convex mirror, `f = R/2`),
//!   `G = 1 + 2L/R`.
//! - **Image depth**: light from an LED point leaves the eye as if from the
//!   virtual image at depth `t_img = −B/D`, where `(y, u) = (A ρ + B u₀, C ρ + D u₀)`
//!   at `t = 0`. For P1, `t_img = f L/(f + L)`.

use super::prescription::Prescription;
use super::trace::PurkinjeImage;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ParaxialImage {
    pub image: PurkinjeImage,
    /// LED-plane height per spot height.
    pub spot_gain: f64,
    /// Depth of the virtual image behind the corneal apex, m.
    pub image_depth_m: f64,
}

/// Trace `(y, u)` from depth `t_start` through the events of `image` and on to `t_end`.
fn paraxial(
    rx: &Prescription,
    image: PurkinjeImage,
    y: f64,
    u: f64,
    t_start: f64,
    t_end: f64,
) -> (f64, f64) {
    let media = [
        rx.index_air,
        rx.index_cornea,
        rx.index_aqueous,
        rx.index_lens,
        rx.index_vitreous,
    ];
    let m = image as usize;
    let (mut y, mut u, mut t) = (y, u, t_start);
    for i in 0..image.event_count() {
        let (si, is_mirror) = image.event(i);
        let s = &rx.surfaces[si];
        let ts = rx.cornea_apex_y_m - s.vertex_y_m;
        y += u * (ts - t);
        t = ts;
        let c = s.curvature_per_m();
        if is_mirror {
            u = -u - 2.0 * c * y;
        } else {
            let (n1, n2) = if i < m {
                (media[si], media[si + 1])
            } else {
                (media[si + 1], media[si])
            };
            u = (n1 * u + (n1 - n2) * c * y) / n2;
        }
    }
    (y + u * (t_end - t), u)
}

/// First-order spot gain and image depth of `image` for the prescription's LED plane.
pub fn paraxial_image(rx: &Prescription, image: PurkinjeImage) -> ParaxialImage {
    let led_t = rx.cornea_apex_y_m - rx.led_plane_y_m;
    let (y_led, _) = paraxial(rx, image, 1.0, 0.0, 0.0, led_t);
    // Columns of the LED → apex matrix: unit height, then unit slope.
    let (b, d) = paraxial(rx, image, 0.0, 1.0, led_t, 0.0);
    ParaxialImage {
        image,
        spot_gain: y_led,
        image_depth_m: -b / d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn p1_matches_the_convex_mirror_formulas() {
        let rx = Prescription::from_scene(&Scene::porcine_default()).unwrap();
        let p1 = paraxial_image(&rx, PurkinjeImage::P1);
        let (r, l) = (8.2e-3, 0.120);
        let f = r / 2.0;
        assert!((p1.spot_gain - (1.0 + 2.0 * l / r)).abs() < 1e-12);
        assert!((p1.image_depth_m - f * l / (f + l)).abs() < 1e-15);
    }
}
