//! Spot appearance from a traced ray bundle around each accepted ray.
//!
//! Around the converged aim `q₀` of a spot, finite-difference traces give two
//! 2×2 Jacobians of the LED-plane hit `h`: `J_q = ∂h/∂q` (aim position at the
//! start plane `y_s`) and `J_a = ∂h/∂a` (aim direction `(a_x, −1, a_z)`).
//! A camera ray through the focus-plane point `F` with direction tilt `a` starts
//! at `q = F − a Δ`, `Δ = y_s − y_focus`. Rays from one LED point satisfy
//! `J_q δq + J_a a = 0`, so the point where they cross the focus plane moves as
//!
//! ```text
//! δF = M a,   M = Δ I − J_q⁻¹ J_a           (defocus; M = 0 at a stigmatic image)
//! δF = J_q⁻¹ δL                               (an LED displaced by δL, a = 0)
//! ```
//!
//! The camera accepts `|a| ≤ NA` and each LED is a uniform disc of diameter
//! `D`. Each image is summarised as a Gaussian with the covariance of those
//! two uniform discs mapped by `M` and `J_q⁻¹` (a disc of radius ρ has variance
//! ρ²/4 per axis) plus diffraction, `σ ≈ 0.21 λ/NA`:
//!
//! ```text
//! Σ = (NA²/4) M Mᵀ + ((D/2)²/4) J_q⁻¹ J_q⁻ᵀ + σ_diff² I
//! ```
//!
//! Power: radiance is conserved along the path up to the Fresnel throughput T,
//! and the étendue of the accepted beam is the LED image area times π NA², so a
//! spot carries power ∝ T · |det J_q⁻¹| (relative units; the renderer
//! calibrates them by the centred P1 peak).

use crate::optics::conic::Vec3;
use crate::optics::solve::{SpotSolution, solve2};
use crate::optics::trace::{PlacedEye, PurkinjeImage, Ray};

/// What a spot looks like at the eye (world x, z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotShape {
    pub led: usize,
    pub image: PurkinjeImage,
    pub center_m: [f64; 2],
    /// Covariance at the eye, m².
    pub covariance_m2: [[f64; 2]; 2],
    /// Relative power (T · |det J_q⁻¹|).
    pub power: f64,
}

fn hit(
    eye: &PlacedEye,
    image: PurkinjeImage,
    plane_y: f64,
    q: [f64; 2],
    a: [f64; 2],
) -> Option<[f64; 2]> {
    let ray = Ray {
        origin: Vec3::new(q[0], eye.start_y_m, q[1]),
        dir: Vec3::new(a[0], -1.0, a[1]).normalize(),
    };
    let t = eye.trace(image, &ray, None).ok()?;
    let (o, d) = (t.exit.origin, t.exit.dir);
    if d.y <= 1e-9 {
        return None;
    }
    let s = (plane_y - o.y) / d.y;
    Some([o.x + s * d.x, o.z + s * d.z])
}

/// Central-difference Jacobian of `h` in the two components of `x`, where
/// `f(x)` is `hit` with `x` as either the aim position or the aim direction.
fn central_jacobian(f: impl Fn([f64; 2]) -> Option<[f64; 2]>, step: f64) -> Option<[[f64; 2]; 2]> {
    let mut j = [[0.0; 2]; 2];
    for axis in 0..2 {
        let mut p = [0.0; 2];
        let mut m = [0.0; 2];
        p[axis] = step;
        m[axis] = -step;
        let (hp, hm) = (f(p)?, f(m)?);
        j[0][axis] = (hp[0] - hm[0]) / (2.0 * step);
        j[1][axis] = (hp[1] - hm[1]) / (2.0 * step);
    }
    Some(j)
}

fn mul(a: &[[f64; 2]; 2], b: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

fn outer_sum(m: &[[f64; 2]; 2], scale: f64, acc: &mut [[f64; 2]; 2]) {
    for i in 0..2 {
        for j in 0..2 {
            acc[i][j] += scale * (m[i][0] * m[j][0] + m[i][1] * m[j][1]);
        }
    }
}

/// Optical settings of the bundle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BundleParams {
    pub numerical_aperture: f64,
    pub led_diameter_m: f64,
    pub wavelength_m: f64,
    /// World y of the camera's focus plane, m.
    pub focus_y_m: f64,
    pub led_plane_y_m: f64,
}

/// The Gaussian summary of one spot, or `None` when the bundle leaves the path.
pub fn spot_shape(eye: &PlacedEye, spot: &SpotSolution, p: &BundleParams) -> Option<SpotShape> {
    let q0 = spot.position_m;
    let image = spot.image;
    let jq = central_jacobian(
        |d| {
            hit(
                eye,
                image,
                p.led_plane_y_m,
                [q0[0] + d[0], q0[1] + d[1]],
                [0.0, 0.0],
            )
        },
        1e-6,
    )?;
    let ja = central_jacobian(|a| hit(eye, image, p.led_plane_y_m, q0, a), 1e-6)?;
    let det = jq[0][0] * jq[1][1] - jq[0][1] * jq[1][0];
    // J_q⁻¹ column by column.
    let c0 = solve2(&jq, [1.0, 0.0])?;
    let c1 = solve2(&jq, [0.0, 1.0])?;
    let jq_inv = [[c0[0], c1[0]], [c0[1], c1[1]]];
    let k = mul(&jq_inv, &ja);
    let delta = eye.start_y_m - p.focus_y_m;
    let m = [[delta - k[0][0], -k[0][1]], [-k[1][0], delta - k[1][1]]];
    let mut cov = [[0.0; 2]; 2];
    outer_sum(&m, 0.25 * p.numerical_aperture.powi(2), &mut cov);
    outer_sum(&jq_inv, 0.25 * (0.5 * p.led_diameter_m).powi(2), &mut cov);
    let sigma_diff = 0.21 * p.wavelength_m / p.numerical_aperture;
    cov[0][0] += sigma_diff * sigma_diff;
    cov[1][1] += sigma_diff * sigma_diff;
    Some(SpotShape {
        led: spot.led,
        image,
        center_m: spot.position_m,
        covariance_m2: cov,
        power: spot.throughput / det.abs(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::paraxial::paraxial_image;
    use crate::optics::pattern::trace_image;
    use crate::optics::{EyePose, Prescription, SolverParams};
    use crate::scene::Scene;

    #[test]
    fn focusing_on_the_paraxial_image_depth_removes_the_defocus_blur() {
        let rx = Prescription::from_scene(&Scene::porcine_default()).unwrap();
        let eye = PlacedEye::new(&rx, &EyePose::default());
        for image in PurkinjeImage::ALL {
            let depth = paraxial_image(&rx, image).image_depth_m;
            let pattern = trace_image(&rx, &eye, image, &SolverParams::default());
            let spot = &pattern.spots[3]; // top LED, nearest the axis in x
            let shape = |focus_y_m: f64| {
                let p = BundleParams {
                    numerical_aperture: 0.02,
                    led_diameter_m: 0.0,
                    wavelength_m: 0.0,
                    focus_y_m,
                    led_plane_y_m: rx.led_plane_y_m,
                };
                spot_shape(&eye, spot, &p).unwrap().covariance_m2
            };
            let at_image = shape(rx.cornea_apex_y_m - depth);
            let off = shape(rx.cornea_apex_y_m - depth - 2e-3);
            // 2 mm of defocus at NA 0.02 gives a ≈ 40 µm blur disc (σ ≈ 20 µm).
            assert!(
                (off[0][0].sqrt() - 20e-6).abs() < 4e-6,
                "{image:?}: {}",
                off[0][0].sqrt()
            );
            // At the image the blur is only the (small-field) aberration.
            assert!(at_image[0][0].sqrt() < 0.15 * off[0][0].sqrt(), "{image:?}");
        }
    }
}
