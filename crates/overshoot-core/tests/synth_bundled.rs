//! The bundled synthetic recording `assets/synthetic_porcine/`: it opens as
//! the app opens it, says it is synthetic (with the command that made it), and
//! the blind analysis recovers its truth (kept apart in `truth/`), also on the
//! lens-only trace (the globe's share read from P1's own track taken out),
//! where the quarter-depth width t¼ is defined.

mod common;

use common::{blind_features, dx_errors_um};
use overshoot_core::imaging::{
    AnalyzeOptions, Calibration, FrameDetection, MetadataOverrides, analyze_source, open_video,
};
use overshoot_core::optics::{Prescription, SolverParams, globe_sensitivity};
use overshoot_core::scene::Scene;
use overshoot_core::signal::globe::{GlobeSlopes, separate_globe};
use overshoot_core::signal::{FeatureParams, Features, Trace, compute_features};
use std::path::PathBuf;

fn asset() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/synthetic_porcine")
}

/// `(dropped, dx_exposure_mm)` of every frame from `truth/frames.csv`.
fn truth_frames() -> Vec<(bool, Option<f64>)> {
    let text = std::fs::read_to_string(asset().join("truth/frames.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (i_drop, i_dx) = (col("dropped"), col("dx_exposure_mm"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[i_drop] == "true", f[i_dx].parse().ok())
        })
        .collect()
}

/// Columns of `truth/clean_trace.csv` by name.
fn clean_trace_columns(names: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(asset().join("truth/clean_trace.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    let mut cols = vec![Vec::new(); names.len()];
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        for (c, &i) in cols.iter_mut().zip(&idx) {
            c.push(f[i].parse().unwrap());
        }
    }
    cols
}

/// The default scene's globe slopes (what `analyze-video` uses).
fn globe_slopes() -> GlobeSlopes {
    let rx = Prescription::from_scene(&Scene::porcine_default()).unwrap();
    let g = globe_sensitivity(&rx, 1.0, &SolverParams::default()).unwrap();
    GlobeSlopes {
        p1_mm_per_deg: g.p1_mm_per_deg,
        dx_mm_per_deg: g.dx_mm_per_deg,
    }
}

/// Features of the blind lens-only trace: Δx − s_Δ·g with g from P1's track
/// (the globe at rest over the last 50 ms), as `analyze-video` computes them.
fn blind_lens_features(dets: &[FrameDetection], cal: &Calibration, stop: f64) -> Features {
    let (dx, p1) = common::dx_and_p1_traces(dets, cal);
    let g = separate_globe(&p1, &dx, globe_slopes(), 0.05, Some(stop)).unwrap();
    let lens = Trace::new(dx.t_s.clone(), g.dx_lens_mm).unwrap();
    compute_features(&lens, Some(stop), &FeatureParams::default()).unwrap()
}

/// Features of the truth's lens-only trace: the exact Δx of every FSI pose
/// minus s_Δ times the true globe angle, on the camera clock.
fn truth_lens_features(t_stop_camera_s: f64) -> Features {
    let c = clean_trace_columns(&["t_camera_s", "dx_exact_mm", "globe_deg"]);
    let s = globe_slopes().dx_mm_per_deg;
    let lens: Vec<f64> = c[1].iter().zip(&c[2]).map(|(d, g)| d - s * g).collect();
    let tr = Trace::new(c[0].clone(), lens).unwrap();
    compute_features(&tr, Some(t_stop_camera_s), &FeatureParams::default()).unwrap()
}

#[test]
fn the_bundled_recording_is_labelled_synthetic_and_its_blind_analysis_matches_its_truth() {
    let dir = asset().join("recording");
    let sidecar = std::fs::read_to_string(dir.join("overshoot-video.json")).unwrap();
    assert!(
        sidecar.contains("SYNTHETIC") && sidecar.contains("overshoot-cli synth"),
        "{sidecar}"
    );
    let mut source = open_video(&dir, &MetadataOverrides::default()).unwrap();
    let meta = source.metadata().clone();
    assert!(meta.synthetic);
    let (cal, defaulted) = Calibration::from_metadata(&meta);
    assert!(defaulted.is_empty(), "{defaulted:?}");
    let dets = analyze_source(
        source.as_mut(),
        &AnalyzeOptions::default(),
        &mut |_, _| {},
        None,
    );
    let (rms, worst, n) = dx_errors_um(&dets, &truth_frames(), cal.mm_per_px());
    // Measured: see assets/synthetic_porcine/README.md.
    assert!(
        rms < 2.0 && worst < 6.0,
        "RMS {rms:.3} µm, worst {worst:.3} µm, {n} frames"
    );
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(asset().join("truth/truth.json")).unwrap())
            .unwrap();
    let clean = &truth["clean_features"];
    let want = |k: &str| {
        clean[k]
            .as_f64()
            .unwrap_or_else(|| panic!("truth {k}: {clean}"))
    };
    let (stop, f) = blind_features(&dets, &cal);
    let t_stop_camera = truth["t_stop_camera_s"].as_f64().unwrap();
    let exposure = truth["exposure_s"].as_f64().unwrap();
    // P1's stop shows half an exposure early (frame times are exposure starts).
    assert!(
        (stop - (t_stop_camera - 0.5 * exposure)).abs() < 3e-4,
        "stop {stop} s, truth {t_stop_camera} s"
    );
    let y = want("y_peak_mm");
    assert!(
        (f.y_peak_mm - y).abs() < 3e-3 + 0.02 * y.abs(),
        "Y_peak {} mm vs truth {y} mm",
        f.y_peak_mm
    );
    // t½ and t¼ of the Δx trace: the pattern's rising side starts in the
    // deceleration, where the turning globe adds s_Δ·g (≈ +0.35 mm 12 ms
    // before the stop) to Δx, so Δx never falls below 41 % of Y_peak before
    // the peak: no quarter-depth crossing in truth or analysis (t½ exists).
    for (name, got) in [("t_half_s", f.t_half_s), ("t_quarter_s", f.t_quarter_s)] {
        match (got, clean[name].as_f64()) {
            (Some(g), Some(w)) => assert!((g - w).abs() < 5e-4, "{name} {g} s vs truth {w} s"),
            (None, None) => {}
            (g, w) => panic!("{name}: analysis {g:?}, truth {w:?}"),
        }
    }
    assert!(clean["t_half_s"].as_f64().is_some(), "{clean}");
    // On the lens-only trace (globe share out) both widths are defined.
    let blind = blind_lens_features(&dets, &cal, stop);
    let truth = truth_lens_features(t_stop_camera);
    for (name, got, want) in [
        ("lens-only t_half", blind.t_half_s, truth.t_half_s),
        ("lens-only t_quarter", blind.t_quarter_s, truth.t_quarter_s),
    ] {
        let (Some(g), Some(w)) = (got, want) else {
            panic!("{name}: analysis {got:?}, truth {want:?}");
        };
        eprintln!(
            "{name}: analysis {:.2} ms, truth {:.2} ms",
            g * 1e3,
            w * 1e3
        );
        // Measured (2026-12-15): t¼ 36.68 ms vs truth 36.68 ms, t½ 27.83 vs
        // 27.66 ms.
        assert!((g - w).abs() < 1e-3, "{name} {g} s vs truth {w} s");
    }
    let y = truth.y_peak_mm;
    assert!(
        (blind.y_peak_mm - y).abs() < 3e-3 + 0.02 * y.abs(),
        "lens-only Y_peak {} mm vs truth {y} mm",
        blind.y_peak_mm
    );
}
