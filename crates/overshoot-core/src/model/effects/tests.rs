//! Each term's own physics, and the registry against the scene and the
//! fast model.

use super::*;
use crate::fsi::rotation::RotationProfile;
use crate::model::fast_supports;
use crate::scene::EffectsParams;
use crate::scene::keys::set_si;
use crate::scene::quantity::Quantity;

fn commanded() -> RotationProfile {
    RotationProfile::default()
}

/// Zero crossings of `y − level` after index `from` (linear interpolation).
fn crossings(t: &[f64], y: &[f64], level: f64, from: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for i in from.max(1)..t.len() {
        let (a, b) = (y[i - 1] - level, y[i] - level);
        if a != 0.0 && a.signum() != b.signum() {
            out.push(t[i - 1] + (t[i] - t[i - 1]) * a / (a - b));
        }
    }
    out
}

#[test]
fn every_term_names_scene_values_and_says_truly_whether_the_fast_model_has_them() {
    let base = Scene::porcine_default();
    for term in REGISTRY {
        assert!(
            !term.params.is_empty() || term.switch.is_some(),
            "{}",
            term.name
        );
        for p in term.params {
            get_si(&base, p.key).unwrap_or_else(|e| panic!("{}: {e}", term.name));
            let (lo, hi) = p.bounds_si(&base).unwrap();
            assert!(lo < hi, "{}: {lo} {hi}", p.key);
            for v in [lo, hi] {
                set_si(&base, p.key, v).unwrap_or_else(|e| panic!("{} = {v}: {e}", p.key));
            }
            assert_eq!(fast_supports(p.key), term.fast, "{}", p.key);
        }
    }
    assert!(term("globe_compliance").is_some() && term("no_such").is_none());
}

#[test]
fn neutral_effects_leave_the_commanded_profile_untouched() {
    let p = effective_rotation(&commanded(), &EffectsParams::default(), 0.3).unwrap();
    assert_eq!(p, commanded());
}

/// The globe on a spring–damper: after the stage stops, its angle rings
/// about the target at ω_d = ω_g √(1−ζ²) and successive peaks shrink by
/// exp(−ζπ/√(1−ζ²)); it settles on the target.
#[test]
fn a_compliant_globe_rings_as_a_damped_oscillator_after_the_stop() {
    let (f_g, z) = (40.0, 0.1);
    let effects = EffectsParams {
        globe_natural_frequency: Quantity::new(f_g, "Hz").unwrap(),
        globe_damping_ratio: z,
        ..Default::default()
    };
    let c = commanded();
    let stop = c.end_s();
    let p = effective_rotation(&c, &effects, 0.4).unwrap();
    let RotationProfile::Sampled { t_s, .. } = &p else {
        panic!("a sampled profile")
    };
    let target = c.angle_rad(stop);
    let t: Vec<f64> = (0..4000).map(|k| stop + k as f64 * 5e-5).collect();
    let angle: Vec<f64> = t.iter().map(|&x| p.angle_rad(x)).collect();
    let zc = crossings(&t, &angle, target, 0);
    assert!(zc.len() >= 6, "{} crossings", zc.len());
    let wd = 2.0 * std::f64::consts::PI * f_g * (1.0 - z * z).sqrt();
    let half_period = (zc[5] - zc[1]) / 4.0;
    let expected = std::f64::consts::PI / wd;
    assert!(
        (half_period / expected - 1.0).abs() < 0.01,
        "half period {half_period} s, expected {expected} s"
    );
    // peaks between crossings
    let peak = |a: f64, b: f64| {
        t.iter()
            .zip(&angle)
            .filter(|(x, _)| **x > a && **x < b)
            .map(|(_, y)| (y - target).abs())
            .fold(0.0, f64::max)
    };
    let ratio = peak(zc[2], zc[3]) / peak(zc[1], zc[2]);
    let expected_ratio = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
    assert!(
        (ratio / expected_ratio - 1.0).abs() < 0.02,
        "peak ratio {ratio}, expected {expected_ratio}"
    );
    assert!(*t_s.last().unwrap() >= 0.4 - 1e-12);
    // starts at rest with the stage
    assert!(p.omega_rad_s(0.0).abs() < 1e-12);
}

/// The overshooting stage peaks at Θ + A at rest (velocity continuous),
/// then rings about Θ at f_s.
#[test]
fn an_overshooting_stage_peaks_past_its_target_and_rings_back() {
    let (a_deg, f_s, z) = (1.5, 25.0, 0.2);
    let effects = EffectsParams {
        stage_overshoot: Quantity::new(a_deg, "deg").unwrap(),
        stage_overshoot_frequency: Quantity::new(f_s, "Hz").unwrap(),
        stage_overshoot_damping_ratio: z,
        ..Default::default()
    };
    let c = commanded();
    let target = c.angle_rad(c.end_s());
    let p = effective_rotation(&c, &effects, 0.4).unwrap();
    let t: Vec<f64> = (0..8000).map(|k| k as f64 * 5e-5).collect();
    let angle: Vec<f64> = t.iter().map(|&x| p.angle_rad(x)).collect();
    let peak = angle.iter().cloned().fold(f64::MIN, f64::max);
    assert!(
        (peak - target - a_deg.to_radians()).abs() < 2e-5,
        "peak {} deg past the target",
        (peak - target).to_degrees()
    );
    // ω continuous: no jump between neighbouring samples beyond the
    // deceleration's own change
    let w: Vec<f64> = t.iter().map(|&x| p.omega_rad_s(x)).collect();
    let decel = 60000f64.to_radians();
    for k in 1..w.len() {
        assert!(
            (w[k] - w[k - 1]).abs() <= 1.05 * decel * 5e-5 + 1e-9,
            "jump at {}",
            t[k]
        );
    }
    let i_peak = angle.iter().position(|&y| y == peak).unwrap();
    let zc = crossings(&t, &angle, target, i_peak);
    let wd = 2.0 * std::f64::consts::PI * f_s * (1.0 - z * z).sqrt();
    let half_period = (zc[3] - zc[1]) / 2.0;
    assert!(
        (half_period * wd / std::f64::consts::PI - 1.0).abs() < 0.01,
        "half period {half_period} s"
    );
}

#[test]
fn impossible_effects_are_refused_by_name() {
    let effects = EffectsParams {
        stage_overshoot: Quantity::new(1.0, "deg").unwrap(),
        stage_overshoot_damping_ratio: 1.5,
        ..Default::default()
    };
    let e = effective_rotation(&commanded(), &effects, 0.3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("stage_overshoot_damping_ratio"), "{e}");
    let measured = RotationProfile::Sampled {
        t_s: vec![0.0, 0.1],
        omega_rad_s: vec![0.0, 0.0],
    };
    let e = effective_rotation(
        &measured,
        &EffectsParams {
            stage_overshoot: Quantity::new(1.0, "deg").unwrap(),
            ..Default::default()
        },
        0.3,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("measured"), "{e}");
}
