//! End-to-end: `fit --target features.json` refuses a bad features file
//! naming the entry, and writes nothing; the bundled Table 2 file reads.

use std::process::Command;

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
}

fn repo_file(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn fit_with(target: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> (bool, String) {
    let o = cli()
        .arg("fit")
        .arg(repo_file("scenes/porcine_ex_vivo_2024.toml"))
        .arg("--target")
        .arg(target)
        .args(["--param", "zonules.youngs_modulus=10kPa..1MPa"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_bad_features_file_is_refused_by_entry_and_nothing_is_written() {
    let dir = std::env::temp_dir().join(format!("overshoot-fit-features-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bundled = std::fs::read_to_string(repo_file("assets/study_table2_features.json")).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        bundled.replace("\"unit\": \"mm\"", "\"unit\": \"um\""),
    )
    .unwrap();
    let out = dir.join("out");
    let (ok, err) = fit_with(&bad, &out, &[]);
    assert!(!ok);
    assert!(err.contains("features[0] (Y_peak): unit 'um'"), "{err}");
    assert!(
        !out.exists(),
        "an output folder was made for a refused target"
    );
    // a window makes no sense for features
    let (ok, err) = fit_with(
        &repo_file("assets/study_table2_features.json"),
        &out,
        &["--window-s", "0..0.1"],
    );
    assert!(!ok);
    assert!(err.contains("no time window"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}
