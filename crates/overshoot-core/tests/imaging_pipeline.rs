//! End to end on a rendered recording with known truth: P1 follows the
//! stage's trapezoidal stop, P4 − P1 has a Gaussian overshoot dip of known
//! depth and widths; detection → alignment from P1 → features.

use overshoot_core::imaging::mraw::{HeaderKind, MrawWriter};
use overshoot_core::imaging::testrender::{RenderSpec, render};
use overshoot_core::imaging::{DetectParams, analyze::detect_frames};
use overshoot_core::signal::align::{P1StopParams, stop_from_p1};
use overshoot_core::signal::{FeatureParams, Trace, compute_features};

const FPS: f64 = 640.0;
const MM_PER_PX: f64 = 0.02;
const T_STOP: f64 = 0.0703;
const DIP_MM: f64 = -0.2621;
const T_HALF: f64 = 0.0158;

/// Stage angle [deg] of a 90° trapezoidal move ending at T_STOP.
fn angle_deg(t: f64) -> f64 {
    let (w, a) = (1700.0, 60000.0);
    let ta = w / a;
    let tc = 90.0 / w - ta;
    let t0 = T_STOP - 2.0 * ta - tc;
    let u = t - t0;
    if u <= 0.0 {
        0.0
    } else if u < ta {
        0.5 * a * u * u
    } else if u < ta + tc {
        0.5 * w * ta + w * (u - ta)
    } else if u < 2.0 * ta + tc {
        let v = u - ta - tc;
        0.5 * w * ta + w * tc + w * v - 0.5 * a * v * v
    } else {
        90.0
    }
}

fn dx_true_mm(t: f64) -> f64 {
    let sigma = T_HALF / (2.0 * (2.0 * 2f64.ln()).sqrt());
    0.236 + DIP_MM * (-(t - T_STOP - 0.011).powi(2) / (2.0 * sigma * sigma)).exp()
}

fn recording(n: usize) -> Vec<overshoot_core::imaging::Frame> {
    (0..n)
        .map(|i| {
            let t = i as f64 / FPS;
            let mut s = RenderSpec::nominal();
            s.width_px = 420;
            s.height_px = 420;
            s.strays.clear();
            s.seed = 100 + i as u64;
            // P1 moves 0.066 mm per degree of globe rotation.
            let p1x = 200.0 + 0.066 * (angle_deg(t) - 90.0) / MM_PER_PX;
            s.place(p1x, 208.4, dx_true_mm(t) / MM_PER_PX, 2.0);
            render(&s, i).0
        })
        .collect()
}

#[test]
fn rendered_overshoot_recording_gives_its_features() {
    let n = 200;
    let frames = recording(n);
    let dets = detect_frames(&frames, &DetectParams::default());
    let t: Vec<f64> = (0..n).map(|i| i as f64 / FPS).collect();
    let dx = Trace::new(
        t.clone(),
        dets.iter()
            .map(|d| d.dx_px.map_or(f64::NAN, |v| v * MM_PER_PX))
            .collect(),
    )
    .unwrap();
    let p1 = Trace::new(
        t.clone(),
        dets.iter()
            .map(|d| {
                d.p1.as_ref()
                    .map_or(f64::NAN, |r| r.center_x_px * MM_PER_PX)
            })
            .collect(),
    )
    .unwrap();
    // Early frames: P1 far off the frame → rejected, not guessed.
    assert!(dets[0].dx_px.is_none());
    let after = (T_STOP * FPS) as usize + 2;
    assert!(
        dets[after..].iter().all(|d| d.dx_px.is_some()),
        "frames after the stop must all be measured"
    );
    for (d, &ti) in dets.iter().zip(&t) {
        if let Some(v) = d.dx_px {
            assert!(
                (v * MM_PER_PX - dx_true_mm(ti)).abs() < 0.005,
                "frame {}: {} vs {}",
                d.index,
                v * MM_PER_PX,
                dx_true_mm(ti)
            );
        }
    }
    let stop = stop_from_p1(&p1, &P1StopParams::default()).unwrap();
    assert!((stop.t_stop_s - T_STOP).abs() < 0.5 / FPS, "{stop:?}");
    let f = compute_features(&dx, Some(stop.t_stop_s), &FeatureParams::default()).unwrap();
    assert!((f.y_peak_mm - DIP_MM).abs() < 0.005, "{f:?}");
    assert!((f.t_half_s.unwrap() - T_HALF).abs() < 5e-4, "{f:?}");
    let quarter = T_HALF * (4f64.ln() / 2f64.ln()).sqrt();
    assert!((f.t_quarter_s.unwrap() - quarter).abs() < 5e-4, "{f:?}");
    assert!((f.t_peak_s - 0.011).abs() < 1e-3, "{f:?}");
    if let Ok(dir) = std::env::var("OVERSHOOT_WRITE_RECORDING") {
        let stem = std::path::Path::new(&dir).join("overshoot-e2e");
        let mut w = MrawWriter::create(&stem, 420, 420, 12, FPS, HeaderKind::Cihx).unwrap();
        for fr in &frames {
            let px: Vec<u16> = match &fr.pixels {
                overshoot_core::imaging::Pixels::U8(d) => {
                    d.iter().map(|&v| v as u16 * 16).collect()
                }
                overshoot_core::imaging::Pixels::U16(d) => d.clone(),
            };
            w.write_frame(
                &overshoot_core::imaging::Frame::from_u16(fr.index, 420, 420, 12, px).unwrap(),
            )
            .unwrap();
        }
        w.finish().unwrap();
    }
}
