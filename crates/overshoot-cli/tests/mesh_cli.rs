//! End-to-end: `overshoot-cli mesh` on the bundled scene, JSON out, MSH round trip.

use std::process::Command;

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[test]
fn meshes_the_default_scene_and_reimports_its_msh() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/porcine_ex_vivo_2024.toml"
    );
    let dir = std::env::temp_dir().join(format!("overshoot-cli-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let msh = dir.join("eye.msh");
    let out = cli()
        .args(["mesh", scene, "--preset", "coarse", "--json", "--out"])
        .arg(&msh)
        .output()
        .unwrap();
    let v = json(&out);
    for key in [
        "elements",
        "nodes",
        "quality_min",
        "quality_mean",
        "regions",
        "seconds",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    let elements = v["elements"].as_u64().unwrap();
    assert!(v["regions"]["lens"]["elements"].as_u64().unwrap() > 0);
    let back = json(
        &cli()
            .args(["mesh", "--import"])
            .arg(&msh)
            .arg("--json")
            .output()
            .unwrap(),
    );
    assert_eq!(back["elements"].as_u64().unwrap(), elements);
    assert_eq!(back["regions"].as_object().unwrap().len(), 10);
    // A VTU file is written too.
    let vtu = dir.join("eye.vtu");
    let out = cli()
        .args(["mesh", scene, "--out"])
        .arg(&vtu)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(std::fs::read_to_string(&vtu).unwrap().contains("<VTKFile"));
    // Errors are reported, not panics.
    let out = cli()
        .args(["mesh", "--import", "/nonexistent.msh"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nonexistent.msh"));
    let _ = std::fs::remove_dir_all(&dir);
}
