//! `overshoot-cli bench video-memory` at a small size: the command runs the
//! memory check end to end, reports a peak RSS per phase read from
//! `/proc/self/status` and a refusal at the right frame for every cut, and
//! removes its recording. (The 10,000-frame figure is measured by hand and
//! recorded in BENCHMARKS.md; no time or memory figure is asserted here
//! beyond the 1 GiB limit.)

use std::process::Command;

#[test]
fn a_small_streamed_check_passes_and_reports_memory_per_phase() {
    let dir = std::env::temp_dir().join(format!("overshoot-vm-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
        .args(["bench", "video-memory", "--frames", "30", "--width", "320"])
        .args([
            "--height",
            "256",
            "--distinct",
            "6",
            "--cuts",
            "2",
            "--json",
        ])
        .arg("--dir")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["passed"], true, "{j}");
    assert_eq!(j["streamed_frames"], 30);
    assert_eq!(j["mismatches"], 0);
    assert_eq!(j["file_bytes"], 30 * 320 * 256 * 3 / 2);
    let phases = j["phases"].as_array().unwrap();
    let names: Vec<&str> = phases
        .iter()
        .map(|p| p["phase"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "write",
            "in-memory reference",
            "streamed analysis",
            "cut 1",
            "cut 2"
        ]
    );
    if cfg!(target_os = "linux") {
        let peak = j["stream_peak_rss_bytes"].as_u64().expect("VmHWM read");
        assert!(peak > 0 && peak < 1 << 30, "{peak}");
    }
    for c in j["cuts"].as_array().unwrap() {
        assert_eq!(c["passed"], true, "{c}");
    }
    // The recording was removed: only the (empty) parent is left.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
