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
    let row = run_case(
        "nominal",
        &study_template(),
        80,
        0,
        7,
        &DetectParams::default(),
        0.02,
    );
    assert_eq!(row.accepted, 80, "{row:?}");
    assert!(row.rms_dx_px < 0.05, "{row:?}");
    assert!(row.rms_dx_um < 1.0, "{row:?}");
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
fn zz_debug_dump() {
    let mut spec = study_template();
    if std::env::var("DBG_NOP4").is_ok() {
        spec.p4.amplitude_dn = 0.0;
    }
    spec.place(203.3, 211.7, 13.1, 2.2);
    let (frame, truth) = render(&spec, 0);
    let d = detect_frame(&frame, &DetectParams::default(), true);
    println!("truth {truth:?} noise {}", d.noise_dn);
    for (i, s) in d.spots.iter().enumerate() {
        println!(
            "{i}: {:.3} {:.3} flux {:.0} peak {:.0} area {} r {:.2}",
            s.x_px, s.y_px, s.flux, s.peak, s.area_px, s.rms_radius_px
        );
    }
    println!("p1 {:?}\np4 {:?}", d.p1, d.p4);
    for c in spec.p1.spot_centres() {
        println!("p1 true {:.3} {:.3}", c.0, c.1);
    }
    for c in spec.p4.spot_centres() {
        println!("p4 true {:.3} {:.3}", c.0, c.1);
    }
}

#[test]
fn zz_debug_rows() {
    let t = study_template();
    let mut p = DetectParams::default();
    println!("{:?}", run_case("nominal", &t, 80, 0, 7, &p, 0.02));
    let mut s = t.clone();
    s.p2_factor = 0.0;
    s.p3_factor = 0.0;
    s.strays.clear();
    println!("{:?}", run_case("noclutter", &s, 80, 0, 7, &p, 0.02));
    let mut s = t.clone();
    s.read_noise_dn = 0.0;
    s.shot_gain = 0.0;
    println!("{:?}", run_case("nonoise", &s, 80, 0, 7, &p, 0.02));
    s.p2_factor = 0.0;
    s.p3_factor = 0.0;
    s.strays.clear();
    println!(
        "{:?}",
        run_case("nonoise-noclutter", &s, 80, 0, 7, &p, 0.02)
    );
    p.spots.level_frac = 0.3;
    println!("{:?}", run_case("nominal lf .3", &t, 80, 0, 7, &p, 0.02));
    println!(
        "{:?}",
        run_case("nonoise-noclutter lf .3", &s, 80, 0, 7, &p, 0.02)
    );
}

#[test]
fn zz_debug_frames() {
    let mut t = study_template();
    t.read_noise_dn = 0.0;
    t.shot_gain = 0.0;
    t.p2_factor = 0.0;
    t.p3_factor = 0.0;
    t.strays.clear();
    for k in 0..12 {
        let mut s = t.clone();
        let fx = (k as f64 * 0.173) % 1.0;
        s.place(
            200.0 + fx,
            205.0 + 0.37 * k as f64 % 1.0,
            10.0 + 0.29 * k as f64,
            1.0,
        );
        let (frame, truth) = render(&s, k);
        let d = detect_frame(&frame, &DetectParams::default(), true);
        let (a, b) = (d.p1.as_ref().unwrap(), d.p4.as_ref().unwrap());
        println!(
            "k {k} p1 err {:+.4} {:+.4} n {} r {:.3} rms {:.4} | p4 err {:+.4} {:+.4} n {} r {:.3} rms {:.4}",
            a.center_x_px - truth.p1_x_px,
            a.center_y_px - truth.p1_y_px,
            a.spots.len(),
            a.radius_px,
            a.rms_residual_px,
            b.center_x_px - truth.p4_x_px,
            b.center_y_px - truth.p4_y_px,
            b.spots.len(),
            b.radius_px,
            b.rms_residual_px
        );
        if k == 0 {
            let c1 = s.p1.spot_centres();
            for &i in &a.spots {
                let sp = &d.spots[i];
                let best = c1
                    .iter()
                    .map(|c| ((c.0 - sp.x_px).powi(2) + (c.1 - sp.y_px).powi(2)).sqrt())
                    .fold(1e9, f64::min);
                println!(
                    "   spot {:.3} {:.3} err {:.4} peak {:.0} area {}",
                    sp.x_px, sp.y_px, best, sp.peak, sp.area_px
                );
            }
        }
    }
}

#[test]
fn zz_debug_case() {
    use overshoot_core::imaging::rng::Rng;
    let mut t = study_template();
    t.read_noise_dn = 0.0;
    t.shot_gain = 0.0;
    t.p2_factor = 0.0;
    t.p3_factor = 0.0;
    t.strays.clear();
    for k in 0..80 {
        let mut rng = Rng::new(7 ^ (k as u64).wrapping_mul(0x9E37_79B9));
        let mut spec = t.clone();
        spec.place(
            210.0 + rng.range(-15.0, 15.0),
            210.0 + rng.range(-15.0, 15.0),
            rng.range(-20.0, 20.0),
            rng.range(-5.0, 5.0),
        );
        let (frame, truth) = render(&spec, k);
        let d = detect_frame(&frame, &DetectParams::default(), true);
        let (a, b) = (d.p1.as_ref().unwrap(), d.p4.as_ref().unwrap());
        let e = d.dx_px.unwrap() - truth.dx_px;
        if e.abs() > 0.02 {
            println!(
                "k {k} dx {:.2} dy {:.2} err {e:+.4} p1 err {:+.4} n {} rms {:.4} | p4 err {:+.4} n {} rms {:.4}",
                truth.dx_px,
                truth.p4_y_px - truth.p1_y_px,
                a.center_x_px - truth.p1_x_px,
                a.spots.len(),
                a.rms_residual_px,
                b.center_x_px - truth.p4_x_px,
                b.spots.len(),
                b.rms_residual_px
            );
        }
    }
}
