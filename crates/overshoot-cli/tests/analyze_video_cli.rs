//! End-to-end: `overshoot-cli analyze-video` on the bundled synthetic
//! recording — the globe angle read from the P1 track against the globe
//! angle the recording was made with (its truth files, kept apart).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn asset(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/synthetic_porcine")
        .join(rel)
}

/// Rows of a CSV with a header, as column → text.
fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap()
}

#[test]
fn globe_angle_from_p1_matches_the_truth_of_the_bundled_recording() {
    let out = std::env::temp_dir().join(format!("overshoot-globe-{}.csv", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
        .arg("analyze-video")
        .arg(asset("recording"))
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--bootstrap", "0"])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let trace = rows(&out);
    let frames = rows(&asset("truth/frames.csv"));
    let motion = rows(&asset("truth/clean_trace.csv"));
    let (t_cam, globe): (Vec<f64>, Vec<f64>) = motion
        .iter()
        .map(|r| (num(r, "t_camera_s"), num(r, "globe_deg")))
        .unzip();
    let truth_at = |t: f64| {
        let k = t_cam.partition_point(|&s| s < t).clamp(1, t_cam.len() - 1);
        let a = (t - t_cam[k - 1]) / (t_cam[k] - t_cam[k - 1]);
        globe[k - 1] * (1.0 - a) + globe[k] * a
    };
    // each frame integrates [start, start + 1/640 s]
    let exposure = 1.0 / 640.0;
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (r, f) in trace.iter().zip(&frames) {
        if r["globe_deg"].is_empty() {
            continue;
        }
        let start = num(f, "camera_time_s");
        let truth = (0..16)
            .map(|j| truth_at(start + (j as f64 + 0.5) * exposure / 16.0))
            .sum::<f64>()
            / 16.0;
        worst = worst.max((num(r, "globe_deg") - truth).abs());
        compared += 1;
    }
    // the recording spans the last 3° of the deceleration and the rest:
    // measured worst 0.004°
    assert!(compared >= 70, "{compared} frames with a globe angle");
    assert!(worst < 0.02, "worst globe error {worst}°");
    let first = &trace[0];
    assert!(
        num(first, "globe_deg") < -2.5,
        "the first frame is still turning"
    );
    assert!(!first["dx_lens_mm"].is_empty());
    let _ = std::fs::remove_file(&out);
}
