//! Detector accuracy on frames with exact truth (imaging::testrender).

use overshoot_core::imaging::accuracy::{run_case, study_template};
use overshoot_core::imaging::testrender::{RenderSpec, render};
use overshoot_core::imaging::{DetectParams, Rejection, detect_frame};

#[test]
fn nominal_full_frame_finds_both_rings_and_dx() {
    let spec = RenderSpec::nominal();
    let (frame, truth) = render(&spec, 0);
    let d = detect_frame(&frame, &DetectParams::default(), true);
    let (p1, p4) = (d.p1.as_ref().unwrap(), d.p4.as_ref().unwrap());
    assert_eq!(p1.spots.len(), 7, "{d:#?}");
    assert_eq!(p4.spots.len(), 7);
    assert!(
        (p1.center_x_px - truth.p1_x_px).abs() < 0.1,
        "{p1:?} vs {truth:?}"
    );
    assert!((p4.center_y_px - truth.p4_y_px).abs() < 0.1);
    assert!((d.dx_px.unwrap() - truth.dx_px).abs() < 0.1);
    assert!(d.confidence > 0.5, "{}", d.confidence);
}

#[test]
fn rms_dx_error_below_005_px_at_nominal_noise() {
    // Nominal noise (2 DN read + shot), P3 and stray reflections present; P2 off
    // (its effect is measured separately below).
    let mut t = study_template();
    t.p2_factor = 0.0;
    let row = run_case("nominal", &t, 80, 0, 7, &DetectParams::default(), 0.02);
    assert_eq!(row.accepted, 80, "{row:?}");
    assert!(row.rms_dx_px < 0.05, "{row:?}");
    assert!(row.rms_dx_um < 1.0, "{row:?}");
}

#[test]
fn p2_clutter_touching_p4_spots_stays_below_01_px() {
    // P2 spots (0.08 of P1) land beside P4 spots for some placements and pull
    // their centroids; measured ≈ 0.055 px RMS with the defaults.
    let row = run_case(
        "p2",
        &study_template(),
        80,
        0,
        7,
        &DetectParams::default(),
        0.02,
    );
    assert_eq!(row.accepted, 80, "{row:?}");
    assert!(row.rms_dx_px < 0.1, "{row:?}");
}

#[test]
fn two_missing_leds_per_ring_still_measured() {
    let row = run_case(
        "missing",
        &study_template(),
        40,
        2,
        9,
        &DetectParams::default(),
        0.02,
    );
    assert!(row.accepted >= 38, "{row:?}");
    assert!(row.rms_dx_px < 0.1, "{row:?}");
}

#[test]
fn frame_without_p4_is_rejected_not_guessed() {
    let mut spec = study_template();
    spec.p4.amplitude_dn = 0.0;
    let (frame, _) = render(&spec, 0);
    let d = detect_frame(&frame, &DetectParams::default(), false);
    assert!(d.dx_px.is_none());
    assert_eq!(d.rejection, Some(Rejection::NoP4), "{d:?}");
    assert_eq!(d.confidence, 0.0);
}

#[test]
fn blank_frame_is_rejected() {
    let mut spec = study_template();
    spec.p1.amplitude_dn = 0.0;
    spec.p4.amplitude_dn = 0.0;
    spec.p2_factor = 0.0;
    spec.p3_factor = 0.0;
    spec.strays.clear();
    let (frame, _) = render(&spec, 0);
    let d = detect_frame(&frame, &DetectParams::default(), false);
    assert_eq!(d.rejection, Some(Rejection::NoRing), "{d:?}");
}

#[test]
fn saturated_rings_keep_p1_and_p4_apart() {
    // Both rings clip at 255 DN: the peaks tie, the fluxes do not.
    let mut t = study_template();
    t.p1.amplitude_dn = 600.0;
    t.p4.amplitude_dn = 300.0;
    let row = run_case("saturated", &t, 40, 0, 5, &DetectParams::default(), 0.02);
    assert_eq!(row.accepted, 40, "{row:?}");
    assert!(row.rms_dx_px < 0.1, "{row:?}");
}

#[test]
fn strong_p3_clutter_is_not_taken_for_p1() {
    // P3 at 0.3 of P1's peak with σ 6 px carries more flux than P1.
    let mut t = study_template();
    t.p2_factor = 0.0;
    t.p3_factor = 0.3;
    let row = run_case("p3", &t, 40, 0, 3, &DetectParams::default(), 0.02);
    assert_eq!(row.accepted, 40, "{row:?}");
    assert!(row.rms_dx_px < 0.1, "{row:?}");
}
