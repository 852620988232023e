//! Whole-path tests: paraxial limit, invariants, symmetry, what moves what.

use super::conic::Vec3;
use super::paraxial::paraxial_image;
use super::trace::Ray;
use super::*;
use crate::scene::Scene;
use crate::scene::quantity::Quantity;

fn rx_of(scene: &Scene) -> Prescription {
    Prescription::from_scene(scene).unwrap()
}

fn default_rx() -> Prescription {
    rx_of(&Scene::porcine_default())
}

const ALL: [PurkinjeImage; 4] = PurkinjeImage::ALL;

#[test]
fn small_aperture_limit_matches_the_paraxial_spot_gain_to_0_1_percent() {
    let mut scene = Scene::porcine_default();
    scene.optics.illuminator.ring_radius = Quantity::new(0.5, "mm").unwrap();
    let rx = rx_of(&scene);
    let pattern = trace_pattern(&rx, &EyePose::default(), &ALL, &SolverParams::default());
    for image in ALL {
        let g = paraxial_image(&rx, image).spot_gain;
        let p = pattern.image(image).unwrap();
        assert_eq!(p.spots.len(), 7, "{image:?}: {:?}", p.missing);
        for s in &p.spots {
            let led = rx.leds_m[s.led];
            let expected = [led[0] / g, led[2] / g];
            let err = (s.position_m[0] - expected[0]).hypot(s.position_m[1] - expected[1]);
            let size = expected[0].hypot(expected[1]);
            assert!(
                err < 1e-3 * size,
                "{image:?} LED {}: rel. error {}",
                s.led,
                err / size
            );
        }
    }
}

#[test]
fn skew_invariant_and_direction_norm_hold_along_every_path_to_1e_12() {
    // A surface of revolution has its normal in the meridional plane, so
    // n (p × d)·ŷ is conserved by refraction and reflection in the centred eye.
    let rx = default_rx();
    let eye = PlacedEye::new(&rx, &EyePose::default());
    for image in ALL {
        for (x, z) in [(0.3e-3, 0.7e-3), (-1.1e-3, 0.2e-3), (0.05e-3, -1.9e-3)] {
            let ray = Ray {
                origin: Vec3::new(x, eye.start_y_m, z),
                dir: Vec3::new(0.02, -1.0, -0.01).normalize(),
            };
            let out = eye.trace(image, &ray, None).unwrap();
            let skew = |n: f64, r: &Ray| n * r.origin.cross(&r.dir).y;
            let before = skew(rx.index_air, &ray);
            let after = skew(rx.index_air, &out.exit);
            assert!(
                (before - after).abs() < 1e-12 * 1e-3,
                "{image:?}: {before} vs {after}"
            );
            assert!((out.exit.dir.norm() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn centred_eye_gives_a_mirror_symmetric_pattern() {
    let rx = default_rx();
    let pattern = trace_pattern(&rx, &EyePose::default(), &ALL, &SolverParams::default());
    for image in ALL {
        let p = pattern.image(image).unwrap();
        assert_eq!(p.spots.len(), 7);
        for i in 0..7 {
            let (a, b) = (p.spots[i].position_m, p.spots[6 - i].position_m);
            assert!((a[0] + b[0]).abs() < 1e-12, "{image:?} {i}: {a:?} {b:?}");
            assert!((a[1] - b[1]).abs() < 1e-12, "{image:?} {i}: {a:?} {b:?}");
        }
        let c = p.circle.unwrap();
        assert!(c.center_m[0].abs() < 1e-12, "{image:?}: {:?}", c.center_m);
        // The LEDs sit on the upper semicircle. P1–P3 (convex mirrors) are erect,
        // P4 (the concave back of the lens) is inverted.
        let up = p.spots[3].position_m[1] > 0.0;
        assert_eq!(up, image != PurkinjeImage::P4, "{image:?}");
    }
    assert!(pattern.dx_p4_p1_m().unwrap().abs() < 1e-12);
}

#[test]
fn pure_decentration_moves_p4_and_not_p1() {
    let rx = default_rx();
    let params = SolverParams::default();
    let centred = trace_pattern(&rx, &EyePose::default(), &ALL, &params);
    let moved = trace_pattern(&rx, &EyePose::from_deg_mm(0.0, 0.5, 0.0), &ALL, &params);
    for image in [PurkinjeImage::P1, PurkinjeImage::P2] {
        let (a, b) = (centred.image(image).unwrap(), moved.image(image).unwrap());
        for (s, t) in a.spots.iter().zip(&b.spots) {
            assert_eq!(s.position_m, t.position_m, "{image:?} moved");
        }
    }
    for image in [PurkinjeImage::P3, PurkinjeImage::P4] {
        let shift = moved.center_m(image).unwrap()[0] - centred.center_m(image).unwrap()[0];
        assert!(shift.abs() > 0.2e-3, "{image:?} moved only {shift}");
    }
}

#[test]
fn solver_converges_over_the_sweep_and_for_turned_globes() {
    let rx = default_rx();
    let params = SolverParams::default();
    for (t, d, g) in [
        (-4.0, -1.0, 0.0),
        (4.0, 1.0, 0.0),
        (4.0, -1.0, 10.0),
        (0.0, 0.0, -20.0),
    ] {
        let pattern = trace_pattern(&rx, &EyePose::from_deg_mm(t, d, g), &ALL, &params);
        for p in &pattern.images {
            assert_eq!(
                p.spots.len(),
                7,
                "{t} {d} {g} {:?}: {:?}",
                p.image,
                p.missing
            );
            for s in &p.spots {
                assert!(s.residual_m <= params.tolerance_m);
            }
        }
    }
}

#[test]
fn globe_rotation_moves_p1_like_the_corneal_centre_of_curvature() {
    // Paraxially the P1 circle centre follows the corneal centre of curvature
    // C (at distance a = apex − R from the rotation centre) scaled by
    // 2D/(2D + R), D the LED distance: dx/dG = −a (π/180) 2D/(2D + R).
    let rx = default_rx();
    let s = globe_sensitivity(&rx, 1.0, &SolverParams::default()).unwrap();
    let r = rx.surfaces[0].radius_m;
    let a = rx.cornea_apex_y_m - r;
    let d = rx.led_plane_y_m - rx.cornea_apex_y_m;
    let expected_mm = -a * 1e3 * 1f64.to_radians() * 2.0 * d / (2.0 * d + r);
    assert!(
        (s.p1_mm_per_deg - expected_mm).abs() < 0.03 * expected_mm.abs(),
        "{} vs {expected_mm}",
        s.p1_mm_per_deg
    );
}

#[test]
fn tilt_response_depends_on_the_pivot() {
    // A spherical back surface rotated about its own centre is unchanged; moving
    // the pivot must change the tilt response (the pivot matters).
    let mut scene = Scene::porcine_default();
    let params = SolverParams::default();
    let at_d = dx_p4_p1_m(
        &rx_of(&scene),
        &EyePose::from_deg_mm(2.0, 0.0, 0.0),
        &params,
    )
    .unwrap();
    scene.optics.tilt_pivot = "E".into();
    let at_e = dx_p4_p1_m(
        &rx_of(&scene),
        &EyePose::from_deg_mm(2.0, 0.0, 0.0),
        &params,
    )
    .unwrap();
    assert!((at_d - at_e).abs() > 0.05e-3, "{at_d} vs {at_e}");
}
