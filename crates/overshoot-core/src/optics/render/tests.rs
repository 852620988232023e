//! Renderer tests: truth where the spots are, brightness order, blur, noise.

use super::raster::{Frame, eye_to_pixel};
use super::*;

fn renderer() -> Renderer {
    Renderer::new(&Scene::porcine_default()).unwrap()
}

/// No background, no read noise, negligible shot noise.
fn noiseless() -> Renderer {
    let mut scene = Scene::porcine_default();
    scene.render.read_noise_electrons = 0.0;
    scene.render.full_well_electrons = 1e7;
    scene.render.background = 0.0;
    Renderer::new(&scene).unwrap()
}

fn still(pose: EyePose) -> PoseHistory {
    PoseHistory::new(vec![0.0], vec![pose]).unwrap()
}

#[test]
fn p1_is_calibrated_and_p4_is_much_dimmer() {
    let r = renderer();
    let shapes = r.spot_shapes(&EyePose::default());
    assert_eq!(shapes.len(), 28);
    let peak = |image| {
        let s = shapes
            .iter()
            .find(|s| s.image == image && s.led == 3)
            .unwrap();
        let px2 = r.pixel_m * r.pixel_m;
        let a = s.covariance_m2[0][0] / px2 + 1.0 / 12.0;
        let d = s.covariance_m2[1][1] / px2 + 1.0 / 12.0;
        let b = s.covariance_m2[0][1] / px2;
        r.power_scale * s.power / (std::f64::consts::TAU * (a * d - b * b).sqrt())
    };
    assert!((peak(PurkinjeImage::P1) - r.params.p1_peak).abs() < 1e-9 * r.params.p1_peak);
    // Fresnel: P4's reflectance is ≈ 10× weaker than P1's, and its spot larger.
    assert!(peak(PurkinjeImage::P4) < 0.2 * peak(PurkinjeImage::P1));
}

#[test]
fn rendered_p1_spot_centroid_matches_the_truth() {
    let r = noiseless();
    let mut frame = Frame::new(r.width, r.height);
    let truth = r.render_frame(&still(EyePose::default()), 0, 0.0, &mut frame);
    let spot = truth
        .spots
        .iter()
        .find(|s| s.image == PurkinjeImage::P1 && s.led == 0)
        .unwrap();
    // Centroid in a 9×9 window around the truth (P1 is far from the other images).
    let (cx, cy) = (spot.x_px.round() as usize, spot.y_px.round() as usize);
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for row in cy - 4..=cy + 4 {
        for col in cx - 4..=cx + 4 {
            let v = frame.data[row * r.width + col] as f64;
            sw += v;
            sx += v * col as f64;
            sy += v * row as f64;
        }
    }
    assert!(
        (sx / sw - spot.x_px).abs() < 0.05,
        "{} vs {}",
        sx / sw,
        spot.x_px
    );
    assert!(
        (sy / sw - spot.y_px).abs() < 0.05,
        "{} vs {}",
        sy / sw,
        spot.y_px
    );
    let p = eye_to_pixel(
        r.width,
        r.height,
        r.pixel_m,
        [spot.x_mm * 1e-3, spot.z_mm * 1e-3],
    );
    assert!((p[0] - spot.x_px).abs() < 1e-12);
    assert!(truth.dx_mm.unwrap().abs() < 1e-9);
}

#[test]
fn motion_over_the_exposure_smears_the_spot_along_x() {
    let r = noiseless();
    // Globe turning 2° during one exposure: P1 moves ≈ 0.15 mm ≈ 7 px.
    let exposure = r.exposure_s;
    let history = PoseHistory::new(
        vec![0.0, exposure],
        vec![EyePose::default(), EyePose::from_deg_mm(0.0, 0.0, 2.0)],
    )
    .unwrap();
    let mut moving = Frame::new(r.width, r.height);
    let mut still_frame = Frame::new(r.width, r.height);
    let t = r.render_frame(&history, 0, 0.0, &mut moving);
    r.render_frame(
        &still(EyePose::from_deg_mm(0.0, 0.0, 1.0)),
        0,
        0.0,
        &mut still_frame,
    );
    // The smear spreads P1's light over ≈ 7 px: its peak drops well below the still one.
    let peak = |f: &Frame, s: &SpotTruth| {
        let (cx, cy) = (s.x_px.round() as usize, s.y_px.round() as usize);
        let mut m = 0.0f32;
        for row in cy - 2..=cy + 2 {
            for col in cx - 6..=cx + 6 {
                m = m.max(f.data[row * r.width + col]);
            }
        }
        m
    };
    let s = t
        .spots
        .iter()
        .find(|s| s.image == PurkinjeImage::P1 && s.led == 0)
        .unwrap();
    let (blurred, sharp) = (peak(&moving, s), peak(&still_frame, s));
    assert!(blurred < 0.5 * sharp, "{blurred} vs {sharp}");
    assert!(sharp > 0.5 * r.params.p1_peak as f32);
}

#[test]
fn noise_is_reproducible_and_has_the_expected_level() {
    let r = renderer();
    let mut a = Frame::new(r.width, r.height);
    let mut b = Frame::new(r.width, r.height);
    r.render_frame(&still(EyePose::default()), 5, 0.0, &mut a);
    r.render_frame(&still(EyePose::default()), 5, 0.0, &mut b);
    assert_eq!(a, b);
    // A corner far from the spots: background 0.03, σ² = 0.03/1e4 + (12/1e4)².
    let corner: Vec<f64> = (0..100)
        .flat_map(|row| (0..100).map(move |col| (row, col)))
        .map(|(row, col)| a.data[row * r.width + col] as f64)
        .collect();
    let mean = corner.iter().sum::<f64>() / corner.len() as f64;
    let var = corner.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / corner.len() as f64;
    let expected = 0.03 / 1e4 + (12.0f64 / 1e4).powi(2);
    assert!((mean - 0.03).abs() < 1e-4, "{mean}");
    assert!((var / expected - 1.0).abs() < 0.05, "{var} vs {expected}");
}

#[test]
fn bad_history_is_a_typed_error() {
    assert!(PoseHistory::new(vec![0.0, 0.0], vec![EyePose::default(); 2]).is_err());
    assert!(PoseHistory::new(vec![], vec![]).is_err());
}

#[test]
fn a_sequence_writes_pngs_and_metadata_with_the_truth() {
    let mut scene = Scene::porcine_default();
    scene.camera.width_px = 160;
    scene.camera.height_px = 128;
    scene.render.png_bit_depth = 16;
    let r = Renderer::new(&scene).unwrap();
    let dir = std::env::temp_dir().join(format!("overshoot-render-{}", std::process::id()));
    let history = still(EyePose::from_deg_mm(1.0, 0.2, 0.0));
    let truth = output::write_sequence(
        &r,
        &history,
        0.0,
        2,
        &dir,
        &crate::progress::Progress::none(),
    )
    .unwrap();
    assert_eq!(truth.len(), 2);
    for k in 0..2 {
        let img = image::open(dir.join(format!("frame_{k:05}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (160, 128));
        assert!(matches!(img, image::DynamicImage::ImageLuma16(_)));
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metadata.json")).unwrap()).unwrap();
    assert_eq!(meta["frame_rate_hz"], 640.0);
    assert!((meta["pixel_at_eye_um"].as_f64().unwrap() - 20.0).abs() < 1e-9);
    let frames = meta["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[0]["spots"].as_array().unwrap().len(), 28);
    assert_eq!(frames[0]["circles"].as_array().unwrap().len(), 4);
    let dx = frames[0]["dx_mm"].as_f64().unwrap();
    let exact = dx_p4_p1_m(
        &r.rx,
        &EyePose::from_deg_mm(1.0, 0.2, 0.0),
        &SolverParams::default(),
    )
    .unwrap();
    assert!((dx - exact * 1e3).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}
