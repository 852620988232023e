//! `overshoot-cli synth` never leaves a half-written output (issue 18,
//! deliverable 3): a rerun replaces the earlier output whole, a run killed
//! with SIGKILL while rendering leaves the earlier output byte for byte as
//! it was (its `DIR.partial` is removed by the next run), and a folder with
//! other files is refused before any work.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Stop time of the motion below, s.
const T_STOP_S: f64 = 0.08;

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
}

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/porcine_ex_vivo_2024.toml")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("overshoot-synth-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A ringing lens after the stop, `after_s` long (the `--motion` CSV).
fn motion_csv(dir: &Path, after_s: f64) -> PathBuf {
    let mut s = String::from("t_s,dec_mm,tilt_deg,globe_deg\n");
    let mut t = 0.06;
    while t <= T_STOP_S + after_s {
        let u = (t - T_STOP_S).max(0.0);
        let ring = (-u / 0.03).exp() * (std::f64::consts::TAU * 12.0 * u).sin();
        let globe = -0.5 * 60000.0 * (T_STOP_S - t).max(0.0).powi(2);
        s += &format!("{t},{},{ring},{globe}\n", -0.2 * ring);
        t += 4e-4;
    }
    let p = dir.join("motion.csv");
    std::fs::write(&p, s).unwrap();
    p
}

fn synth(motion: &Path, out: &Path, seed: u64, max_frames: usize) -> Command {
    let mut c = cli();
    c.arg("synth")
        .arg(scene())
        .arg("--motion")
        .arg(motion)
        .arg("--t-stop-s")
        .arg(T_STOP_S.to_string())
        .arg("--out")
        .arg(out)
        .args(["--seed", &seed.to_string(), "--crop", "64x48"])
        .args(["--max-frames", &max_frames.to_string()]);
    c
}

fn run_ok(mut c: Command) {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every file under `dir` (relative path → bytes).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn truth_seed(out: &Path) -> u64 {
    let t: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("truth/truth.json")).unwrap()).unwrap();
    t["seed"].as_u64().unwrap()
}

#[test]
fn a_rerun_replaces_the_output_whole() {
    let dir = temp_dir("rerun");
    let motion = motion_csv(&dir, 0.02);
    let out = dir.join("exp");
    run_ok(synth(&motion, &out, 1, 6));
    let first = files(&out);
    assert!(first.contains_key("truth/motion.csv"), "{:?}", first.keys());
    assert!(first.contains_key("recording/overshoot-video.json"));
    assert!(first.contains_key(".overshoot-output"));
    run_ok(synth(&motion, &out, 2, 4));
    assert_eq!(truth_seed(&out), 2);
    let second = files(&out);
    // The rerun wrote fewer frames: none of the first run's is left over.
    let frames = |f: &BTreeMap<String, Vec<u8>>| f.keys().filter(|k| k.ends_with(".png")).count();
    assert_eq!((frames(&first), frames(&second)), (6, 4));
    assert!(!dir.join("exp.partial").exists() && !dir.join("exp.previous").exists());
}

#[test]
fn a_run_killed_while_rendering_leaves_the_earlier_output_intact() {
    let dir = temp_dir("kill");
    let out = dir.join("exp");
    run_ok(synth(&motion_csv(&dir, 0.02), &out, 1, 5));
    let before = files(&out);
    // A long run (up to 600 frames), killed once it has rendered a few.
    let long = motion_csv(&dir, 1.0);
    let mut child = synth(&long, &out, 9, 600)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let partial = dir.join("exp.partial").join("recording");
    let start = Instant::now();
    let rendered = || {
        std::fs::read_dir(&partial).map_or(0, |d| {
            d.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "png"))
            })
            .count()
        })
    };
    while rendered() < 3 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no frames rendered"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL: no clean-up runs
    child.wait().unwrap();
    assert_eq!(files(&out), before, "the earlier output changed");
    assert!(partial.exists(), "the killed run's partial folder is left");
    // The next run removes the leftover and completes.
    run_ok(synth(&motion_csv(&dir, 0.02), &out, 3, 5));
    assert_eq!(truth_seed(&out), 3);
    assert!(!dir.join("exp.partial").exists());
}

#[test]
fn a_folder_with_other_files_is_refused_before_the_run() {
    let dir = temp_dir("foreign");
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "mine").unwrap();
    let out = synth(&motion_csv(&dir, 0.02), &mine, 1, 4)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("notes.txt") && err.contains("not an earlier output"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(!mine.join("recording").exists() && !dir.join("mine.partial").exists());
}
