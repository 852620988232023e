//! The recovery file's format: round trip, refusals, atomic replacement,
//! moving a bad file aside, the folder's choice.

use super::*;
use std::ffi::OsString;

/// A fresh folder under the system temporary folder, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "overshoot-recovery-unit-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn edited_scene() -> Scene {
    overshoot_core::scene::keys::set_si(
        &Scene::porcine_default(),
        "geometry.lens_thickness",
        7.1e-3,
    )
    .unwrap()
}

fn full_snapshot() -> Snapshot {
    let mut s = Snapshot::new(SceneState {
        dirty: true,
        path: Some(PathBuf::from("/home/me/eye.toml")),
        toml: edited_scene().to_toml(),
    });
    s.recording = Some(RecordingState {
        path: PathBuf::from("/data/run7.cihx"),
        overrides: MetadataOverrides {
            fps: Some(2000.0),
            ..MetadataOverrides::default()
        },
        analysed: true,
    });
    s.fit = Some(ResultState {
        summary: "zonules.youngs_modulus = 95 kPa".into(),
        json: "{\"chi2\": 1.5}".into(),
        scene_toml: Some(Scene::porcine_default().to_toml()),
    });
    s.diagnosis = Some(ResultState {
        summary: "explained by rotation.angle".into(),
        json: "{}".into(),
        scene_toml: None,
    });
    s
}

#[test]
fn a_snapshot_round_trips_through_its_file() {
    let dir = TempDir::new("round-trip");
    let path = dir.0.join(FILE_NAME);
    let snapshot = full_snapshot();
    write(&path, &snapshot).unwrap();
    let back = read(&path).unwrap();
    assert_eq!(back.snapshot, snapshot);
    assert_eq!(back.scene, edited_scene());
    // Only the scene, no optional part: also round-trips.
    let bare = Snapshot::new(SceneState {
        dirty: false,
        path: None,
        toml: Scene::porcine_default().to_toml(),
    });
    write(&path, &bare).unwrap();
    assert_eq!(read(&path).unwrap().snapshot, bare);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# Overshoot recovery file"), "{text}");
    assert!(text.contains("format = \"overshoot-recovery\""), "{text}");
}

#[test]
fn a_corrupt_file_is_refused_with_the_file_named() {
    let path = Path::new("/state/recovery.toml");
    let good = full_snapshot().to_text(path).unwrap();
    let cases = [
        ("half a file", good[..good.len() / 2].to_string()),
        ("not TOML", "\u{0}\u{1}garbage ]]".to_string()),
        ("empty", String::new()),
        ("other format", good.replace(FORMAT, "overshoot-scene")),
        (
            "unknown key",
            good.replacen("[scene]", "[scene]\ncolour = \"red\"", 1),
        ),
        (
            "scene that is not a scene",
            scene_text(&good, "format = 1\n"),
        ),
        (
            "scene of a bad value",
            scene_text(&good, &bad_value_scene()),
        ),
    ];
    for (what, text) in cases {
        let error = parse(&text, path).expect_err(what).to_string();
        assert!(
            error.starts_with("/state/recovery.toml: "),
            "{what}: {error}"
        );
    }
    let refused = parse(&cases_missing_format(&good), path).unwrap_err();
    assert!(
        matches!(refused, RecoveryError::Corrupt { .. }),
        "{refused}"
    );
    assert!(refused.to_string().contains("no `format"), "{refused}");
}

/// `good` with its scene text replaced by `scene`.
fn scene_text(good: &str, scene: &str) -> String {
    let mut s = parse(good, Path::new("x")).unwrap().snapshot;
    s.scene.toml = scene.to_string();
    s.to_text(Path::new("x")).unwrap()
}

/// The default scene with a lens thickness in a unit of pressure.
fn bad_value_scene() -> String {
    let text = Scene::porcine_default().to_toml();
    let line = text
        .lines()
        .find(|l| l.starts_with("lens_thickness = "))
        .expect("the scene writes lens_thickness")
        .to_string();
    text.replace(&line, "lens_thickness = \"7 MPa\"")
}

fn cases_missing_format(good: &str) -> String {
    good.replacen("format = \"overshoot-recovery\"", "", 1)
}

#[test]
fn a_file_of_another_version_is_refused_as_such() {
    let path = Path::new("recovery.toml");
    let newer = full_snapshot().to_text(path).unwrap().replacen(
        "version = 1",
        "version = 2\nnew_key = 3",
        1,
    );
    match parse(&newer, path) {
        Err(RecoveryError::Version {
            found: 2,
            supported: 1,
            ..
        }) => {}
        other => panic!("expected a version refusal, got {other:?}"),
    }
    let message = parse(&newer, path).unwrap_err().to_string();
    assert!(message.contains("version 2"), "{message}");
}

#[test]
fn a_file_that_cannot_be_read_names_the_file() {
    let dir = TempDir::new("unreadable");
    let error = read(&dir.0.join(FILE_NAME)).unwrap_err();
    assert!(matches!(error, RecoveryError::Read { .. }));
    assert!(error.to_string().contains(FILE_NAME), "{error}");
}

#[test]
fn a_replaced_file_is_the_old_one_or_the_new_one_and_leaves_no_temporary() {
    let dir = TempDir::new("atomic");
    let path = dir.0.join(FILE_NAME);
    let mut old = full_snapshot();
    old.pid = 1;
    write(&path, &old).unwrap();
    // A reader racing the writer sees one of the two whole files.
    let reader_path = path.clone();
    let reader = std::thread::spawn(move || {
        let mut pids = std::collections::BTreeSet::new();
        for _ in 0..200 {
            let r = read(&reader_path).expect("a whole file at every instant");
            pids.insert(r.snapshot.pid);
        }
        pids
    });
    for pid in 2..60 {
        let mut new = full_snapshot();
        new.pid = pid;
        write(&path, &new).unwrap();
    }
    let seen = reader.join().unwrap();
    assert!(seen.iter().all(|p| (1..60).contains(p)), "{seen:?}");
    assert_eq!(read(&path).unwrap().snapshot.pid, 59);
    let names: Vec<OsString> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![OsString::from(FILE_NAME)], "temporaries left");
}

#[test]
fn a_failed_write_leaves_the_previous_file() {
    let dir = TempDir::new("failed-write");
    let path = dir.0.join(FILE_NAME);
    let old = full_snapshot();
    write(&path, &old).unwrap();
    // A path that cannot be encoded refuses before touching the file.
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStringExt;
        let mut bad = full_snapshot();
        bad.scene.path = Some(PathBuf::from(OsString::from_vec(vec![0x66, 0xff, 0x6f])));
        let error = write(&path, &bad).unwrap_err();
        assert!(matches!(error, RecoveryError::Write { .. }), "{error}");
        assert_eq!(read(&path).unwrap().snapshot, old);
    }
}

#[test]
fn a_bad_file_is_moved_aside_never_deleted() {
    let dir = TempDir::new("aside");
    let path = dir.0.join(FILE_NAME);
    std::fs::write(&path, "garbage one").unwrap();
    let first = move_aside(&path).unwrap();
    assert_eq!(first, dir.0.join("recovery.toml.bad"));
    std::fs::write(&path, "garbage two").unwrap();
    let second = move_aside(&path).unwrap();
    assert_eq!(second, dir.0.join("recovery.toml.bad.2"));
    assert!(!path.exists());
    assert_eq!(std::fs::read_to_string(first).unwrap(), "garbage one");
    assert_eq!(std::fs::read_to_string(second).unwrap(), "garbage two");
}

#[test]
fn the_folder_follows_the_environment() {
    let env = |pairs: &[(&'static str, &'static str)]| {
        let pairs = pairs.to_vec();
        move |name: &str| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| OsString::from(v))
        }
    };
    let all = [
        (DIR_ENV, "/tmp/rec"),
        ("XDG_STATE_HOME", "/state"),
        ("HOME", "/home/me"),
    ];
    assert_eq!(dir_from_env(env(&all)), Some(PathBuf::from("/tmp/rec")));
    assert_eq!(
        dir_from_env(env(&[("XDG_STATE_HOME", "/state"), ("HOME", "/home/me")])),
        Some(PathBuf::from("/state/overshoot"))
    );
    // A relative or empty XDG_STATE_HOME is ignored, as the spec asks.
    assert_eq!(
        dir_from_env(env(&[("XDG_STATE_HOME", "state"), ("HOME", "/home/me")])),
        Some(PathBuf::from("/home/me/.local/state/overshoot"))
    );
    assert_eq!(
        dir_from_env(env(&[(DIR_ENV, ""), ("HOME", "/home/me")])),
        Some(PathBuf::from("/home/me/.local/state/overshoot"))
    );
    assert_eq!(dir_from_env(env(&[])), None);
}
