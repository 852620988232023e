//! End-to-end: `overshoot-cli simulate` on case files — a coarse CFD1
//! against the Turek–Hron reference, a short transient spin-up writing the
//! whole file set, and malformed case files giving `file:line: key` errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overshoot-cli"))
}

fn benchmarks() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/benchmarks")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("overshoot-sim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// The shipped CFD1 case file with the mesh of `ChannelResolution::level(0)`
/// (6 mm on the body, 30 mm on the walls) written next to the original mesh settings.
fn coarse_cfd1(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(benchmarks().join("turek_hron_cfd1.toml")).unwrap();
    let text = text
        .replace("body_spacing = \"0.0015 m\"", "body_spacing = \"0.006 m\"")
        .replace("wall_spacing = \"0.015 m\"", "wall_spacing = \"0.03 m\"")
        .replace(
            "max_cell_area = \"2e-4 m^2\"",
            "max_cell_area = \"8e-4 m^2\"",
        );
    assert!(
        text.contains("0.006 m"),
        "mesh keys of the shipped file changed"
    );
    let path = dir.join("cfd1_coarse.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// CFD1 on the coarse channel mesh (7.6k unknowns): drag within 1 % and
/// lift within 4 % of Turek & Hron's 14.29 / 1.119. Measured: drag 14.3226
/// (+0.23 %), lift 1.0897 (−2.6 %); the `cfd` mesh of the shipped file
/// reaches +0.04 % / +0.01 %.
#[test]
fn coarse_cfd1_matches_the_reference_forces() {
    let dir = temp_dir("cfd1");
    let case = coarse_cfd1(&dir);
    let out = cli()
        .arg("simulate")
        .arg(&case)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--json")
        .output()
        .unwrap();
    let v = json(&out);
    let drag = v["forces"]["body"]["drag_n_per_m"].as_f64().unwrap();
    let lift = v["forces"]["body"]["lift_n_per_m"].as_f64().unwrap();
    let msg = format!("coarse CFD1: drag {drag}, lift {lift}");
    assert!((drag - 14.29).abs() / 14.29 < 0.01, "{msg}");
    assert!((lift - 1.119).abs() / 1.119 < 0.04, "{msg}");
    assert_eq!(v["mode"], "steady");
    assert!(v["unknowns"].as_u64().unwrap() > 1000);
    let forces = std::fs::read_to_string(dir.join("out/forces.csv")).unwrap();
    assert!(forces.starts_with("t_s,boundary,drag_n_per_m,lift_n_per_m\n"));
    assert!(forces.contains(",body,"), "{forces}");
    // the references of the file are echoed with their deviation
    let refs = v["references"].as_array().unwrap();
    assert_eq!(refs.len(), 2);
    assert!(dir.join("out/fields.pvd").exists());
    assert!(dir.join("out/fields_00000.vtu").exists());
}

/// A short transient run writes every file, with a progress bar on stderr.
#[test]
fn transient_spin_up_writes_the_file_set() {
    let dir = temp_dir("spin");
    let out = cli()
        .arg("simulate")
        .arg(benchmarks().join("spin_up.toml"))
        .args(["--end-s", "0.01", "--out"])
        .arg(&dir)
        .arg("--json")
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["mode"], "transient");
    assert_eq!(v["steps"], 20);
    assert!(String::from_utf8_lossy(&out.stderr).contains("100.0%"));
    for f in [
        "lens_pose.csv",
        "probes.csv",
        "energy.csv",
        "fields.pvd",
        "summary.json",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let probes = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    assert!(probes.starts_with("t_s,probe,u_x_m,u_y_m,v_x_m_s,v_y_m_s\n"));
    assert!(probes.lines().count() > 3);
    assert!(!dir.join("forces.csv").exists(), "no forces were requested");
    let closure = v["energy"]["closure_rel"].as_f64().unwrap();
    // the full 0.1 s run closes to 1.8e-8 (measured)
    assert!(closure < 1e-6, "energy closure {closure}");
    let pvd = std::fs::read_to_string(dir.join("fields.pvd")).unwrap();
    assert!(pvd.contains("fields_00001.vtu"), "{pvd}");
    // stresses per triangle: the spinning-up fluid has viscous shear
    let vtu = std::fs::read_to_string(dir.join("fields_00001.vtu")).unwrap();
    let block = |name: &str| -> Vec<f64> {
        let start = vtu
            .find(&format!("Name=\"{name}\""))
            .unwrap_or_else(|| panic!("{name} missing"));
        let body = &vtu[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let vm = block("von_mises_pa");
    let sigma = block("stress_pa");
    assert_eq!(sigma.len(), 9 * vm.len());
    assert!(vm.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert!(
        vm.iter().any(|x| *x > 0.0),
        "no viscous stress in a spinning-up fluid"
    );
}

fn run_bad(name: &str, text: &str) -> String {
    let dir = temp_dir(name);
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let out = cli()
        .arg("simulate")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success(), "a bad case file must fail");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn malformed_case_files_name_file_line_and_key() {
    let good = std::fs::read_to_string(benchmarks().join("turek_hron_cfd1.toml")).unwrap();
    // a wrong unit
    let text = good.replace("mean = \"0.2 m/s\"", "mean = \"0.2 Pa\"");
    let line = text.lines().position(|l| l.starts_with("mean =")).unwrap() + 1;
    let err = run_bad("unit", &text);
    assert!(
        err.contains(&format!("bad.toml:{line}: boundaries.inlet.mean:")),
        "{err}"
    );
    assert!(err.contains("m/s"), "{err}");
    // a boundary the mesh does not have
    let text = good.replace("[boundaries.walls]", "[boundaries.wall]");
    let line = text.lines().position(|l| l == "[boundaries.wall]").unwrap() + 1;
    let err = run_bad("tag", &text);
    assert!(
        err.contains(&format!("bad.toml:{line}: boundaries.wall")),
        "{err}"
    );
    assert!(err.contains("inlet, outlet, walls, cylinder, bar"), "{err}");
    // broken TOML
    let err = run_bad("syntax", "format = 1\nname = \"x\n");
    assert!(err.contains("bad.toml:"), "{err}");
    // a reference to a result the case does not produce
    let text = good.replace("forces.body.lift_n_per_m", "forces.flag.lift_n_per_m");
    let err = run_bad("reference", &text);
    assert!(err.contains("references[1].quantity"), "{err}");
}

/// `--check` turns a reference outside its tolerance into exit code 1.
#[test]
fn check_fails_when_a_reference_is_missed() {
    let dir = temp_dir("check");
    let case = coarse_cfd1(&dir);
    let text = std::fs::read_to_string(&case)
        .unwrap()
        .replace("value = 14.29", "value = 20.0");
    std::fs::write(&case, text).unwrap();
    let out = cli()
        .arg("simulate")
        .arg(&case)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--check")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("OUTSIDE"), "{stdout}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside their reference tolerance"));
}

/// A run that blows up (explicit convection at a cell CFL of ~10) stops
/// with the time, step and region, once, on its own line.
#[test]
fn diverging_run_names_time_step_and_region() {
    let text = r#"format = 1
name = "unstable explicit convection"

[mesh]
source = "rectangle"
width = "2 m"
height = "1 m"
cells_x = 8
cells_y = 4

[regions.domain]
material = "fluid"
density = "1 kg/m^3"
viscosity = "1e-4 Pa*s"

[boundaries.left]
condition = "velocity"
profile = "parabolic"
mean = "50 m/s"
direction = [1.0, 0.0]

[boundaries.right]
condition = "traction_free"

[boundaries.top]
condition = "no_slip"

[boundaries.bottom]
condition = "no_slip"

[time]
mode = "transient"
step = "0.05 s"
end = "5 s"
output_interval = "0.05 s"

[physics]
convection = true
"#;
    let err = run_bad("diverge", text);
    let line = err
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error line in {err}"));
    assert!(line.contains("diverged at t = "), "{line}");
    assert!(
        line.contains("(step ") && line.contains("in region `domain`"),
        "{line}"
    );
    assert_eq!(line.matches("diverged").count(), 1, "{line}");
}

/// `--reduced-states` on the eye scene: the reduced-order model writes the
/// same file set, says what it is in the summary, and is refused for case
/// files with a message that names the flag.
#[test]
fn reduced_model_simulates_the_eye_scene_and_refuses_case_files() {
    let dir = temp_dir("reduced");
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/porcine_ex_vivo_2024.toml");
    let out = cli()
        .arg("simulate")
        .arg(&scene)
        .args([
            "--preset",
            "coarse",
            "--end-s",
            "0.02",
            "--reduced-states",
            "8",
            "--vtu-every",
            "0",
            "--out",
        ])
        .arg(&dir)
        .arg("--json")
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["reduced_model"]["states_per_sequence"], 8);
    let dim = v["reduced_model"]["dimension"].as_u64().unwrap();
    assert!(dim > 10 && dim <= 48, "dimension {dim}");
    assert_eq!(v["steps"], 100);
    let pose = std::fs::read_to_string(dir.join("lens_pose.csv")).unwrap();
    assert!(pose.lines().count() > 40, "{pose}");
    let closure = v["energy"]["closure_rel"].as_f64().unwrap();
    assert!(closure < 1e-8, "energy closure {closure}");
    let refused = cli()
        .arg("simulate")
        .arg(benchmarks().join("spin_up.toml"))
        .args(["--reduced-states", "8", "--out"])
        .arg(temp_dir("reduced-case"))
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("--reduced-states"), "{err}");
}
