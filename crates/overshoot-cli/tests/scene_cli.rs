//! End-to-end: the CLI validates scene files and reports errors with lines.

use std::process::Command;

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
}

fn repo_file(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

#[test]
fn default_scene_is_valid_and_prints_json() {
    let out = cli()
        .arg("scene")
        .arg(repo_file("scenes/porcine_ex_vivo_2024.toml"))
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["zonules"]["youngs_modulus"], "950.0 kPa");
}

#[test]
fn bad_scene_fails_with_file_line_and_field() {
    let dir = std::env::temp_dir().join(format!("overshoot-cli-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo_file("scenes/porcine_ex_vivo_2024.toml"))
        .unwrap()
        .replace("iop = \"15 mmHg\"", "iop = \"500 mmHg\"");
    let path = dir.join("bad.toml");
    std::fs::write(&path, &text).unwrap();
    let out = cli().arg("scene").arg(&path).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let line = text.lines().position(|l| l.contains("500 mmHg")).unwrap() + 1;
    assert!(
        err.contains(&format!("bad.toml:{line}: pressure.iop")),
        "{err}"
    );
    assert!(err.contains("allowed 0 mmHg … 100 mmHg"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn terms_lists_each_model_term_with_its_scene_keys_and_reduced_support() {
    let out = cli().args(["terms", "--json"]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let model = v["model_terms"].as_array().expect("model terms");
    let gravity = model
        .iter()
        .find(|t| t["name"] == "gravity")
        .expect("gravity");
    assert_eq!(
        gravity["reduced_model"],
        "refused: gravity is not projected"
    );
    assert_eq!(gravity["scene_keys"][0]["key"], "effects.gravity");
    assert_eq!(gravity["scene_keys"][0]["unit"], "m/s^2");
    let pretension = model
        .iter()
        .find(|t| t["name"] == "pretension")
        .expect("pretension");
    assert_eq!(pretension["reduced_model"], "projected");
    let effects = v["effect_terms"].as_array().expect("effect terms");
    assert!(effects.iter().any(|t| t["name"] == "globe_compliance"));
    let text = cli().arg("terms").output().unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("effects.gravity [m/s^2]"), "{text}");
}
