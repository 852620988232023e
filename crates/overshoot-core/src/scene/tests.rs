//! Scene format tests: the default loads, round-trips, and bad input gives
//! errors that name the file, the line, the field and the allowed range.

use super::*;
use std::path::Path;

fn load_str(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str(text, Path::new("test.toml"))
}

fn default_text() -> &'static str {
    PORCINE_EX_VIVO_2024_TOML
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle present")
        + 1
}

#[test]
fn default_scene_loads_with_study_values() {
    let s = Scene::porcine_default();
    assert_eq!(s.zonules.youngs_modulus.si(), 950e3);
    assert_eq!(s.zonules.poisson_ratio, 0.49);
    assert!((s.zonules.thickness.si() - 50e-6).abs() < 1e-15);
    assert_eq!(s.materials.lens.youngs_modulus.si(), 1.5e6);
    assert!((s.pressure.iop.si() - 15.0 * quantity::PA_PER_MMHG).abs() < 1e-9);
    assert_eq!(s.optics.index_lens, 1.4617);
    assert_eq!(s.camera.width_px, 1280);
    assert!((s.camera.pixel_at_eye_m() - 20e-6).abs() < 1e-15);
    match &s.rotation {
        RotationParams::Trapezoidal { peak_velocity, .. } => {
            assert!((peak_velocity.si() - 1700f64.to_radians()).abs() < 1e-12)
        }
        other => panic!("default rotation should be trapezoidal, got {other:?}"),
    }
}

#[test]
fn load_save_load_is_identical() {
    let a = Scene::porcine_default();
    let text = a.to_toml();
    let b = load_str(&text).expect("saved scene loads");
    assert_eq!(a, b);
    assert_eq!(text, b.to_toml());
    let dir = std::env::temp_dir().join(format!("overshoot-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("round.toml");
    a.save(&path).unwrap();
    assert_eq!(Scene::load(&path).unwrap(), a);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unknown_key_names_line_and_key() {
    let text = default_text().replace("lens_thickness = ", "lens_thicknes = ");
    let err = load_str(&text).unwrap_err().to_string();
    assert!(err.contains("test.toml:"), "{err}");
    assert!(err.contains("lens_thicknes"), "{err}");
    let line = line_of(&text, "lens_thicknes =");
    assert!(
        err.contains(&format!(":{line}")),
        "expected line {line}: {err}"
    );
}

#[test]
fn wrong_unit_is_refused_with_line_and_accepted_units() {
    let text = default_text().replace("thickness = \"50 um\"", "thickness = \"50 kPa\"");
    let err = load_str(&text).unwrap_err().to_string();
    let line = line_of(&text, "\"50 kPa\"");
    assert!(err.contains(&format!("test.toml:{line}")), "{err}");
    assert!(err.contains("not a unit of length"), "{err}");
    assert!(err.contains("um"), "{err}");
}

#[test]
fn missing_unit_is_refused() {
    let text = default_text().replace("iop = \"15 mmHg\"", "iop = 15");
    let err = load_str(&text).unwrap_err().to_string();
    assert!(err.contains("no unit"), "{err}");
    assert!(
        err.contains(&format!(":{}", line_of(&text, "iop = 15"))),
        "{err}"
    );
}

#[test]
fn out_of_range_names_field_line_and_range() {
    let text = default_text().replace(
        "poisson_ratio = 0.49                   #",
        "poisson_ratio = 0.7 #",
    );
    let err = load_str(&text).unwrap_err().to_string();
    let line = line_of(&text, "poisson_ratio = 0.7");
    assert!(
        err.contains(&format!("test.toml:{line}: zonules.poisson_ratio")),
        "{err}"
    );
    assert!(err.contains("allowed 0 … 0.4999"), "{err}");
}

#[test]
fn every_problem_is_reported() {
    let text = default_text()
        .replace("lens_thickness = \"7.4 mm\"", "lens_thickness = \"70 mm\"")
        .replace("iop = \"15 mmHg\"", "iop = \"-3 mmHg\"");
    let err = load_str(&text).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, SceneError::Many(ref v) if v.len() == 2),
        "{msg}"
    );
    assert!(
        msg.contains("geometry.lens_thickness") && msg.contains("pressure.iop"),
        "{msg}"
    );
}

#[test]
fn damping_points_must_increase_and_report_their_index() {
    let text = default_text().replace("time = \"0.125 s\"", "time = \"0.05 s\"");
    let err = load_str(&text).unwrap_err().to_string();
    assert!(err.contains("damping.points[2].time"), "{err}");
    assert!(
        err.contains(&format!(":{}", line_of(&text, "time = \"0.05 s\""))),
        "{err}"
    );
}

#[test]
fn format_version_is_checked() {
    let text = default_text().replace("format = 1", "format = 2");
    assert!(matches!(
        load_str(&text),
        Err(SceneError::Format { found: 2, .. })
    ));
    let text = default_text().replace("format = 1", "");
    assert!(
        load_str(&text)
            .unwrap_err()
            .to_string()
            .contains("format = 1")
    );
}

#[test]
fn syntax_error_has_a_line() {
    let text = default_text().replace("[pressure]", "[pressure");
    let err = load_str(&text).unwrap_err();
    match err {
        SceneError::Parse { line: Some(l), .. } => assert_eq!(l, line_of(&text, "[pressure")),
        other => panic!("expected a parse error with a line, got {other}"),
    }
}

#[test]
fn damping_function_passes_through_points_and_stays_monotone() {
    let s = Scene::porcine_default();
    let d = &s.damping;
    for p in &d.points {
        assert!((d.value_pa_s(p.time.si()) - p.value.si()).abs() < 1e-9);
    }
    assert_eq!(d.value_pa_s(-1.0), 100.0);
    assert_eq!(d.value_pa_s(10.0), 400.0);
    // Between C_min (0.085 s) and C_max (0.2 s) the function only rises.
    let mut last = d.value_pa_s(0.085);
    for i in 1..=100 {
        let c = d.value_pa_s(0.085 + 0.115 * i as f64 / 100.0);
        assert!(c >= last - 1e-9, "not monotone at step {i}");
        assert!(c <= 400.0 + 1e-9);
        last = c;
    }
}

#[test]
fn zonule_pretension_defaults_to_none_and_reaches_the_solver() {
    use crate::fsi::from_scene::params_from_scene;
    use crate::geometry::EyeGeometry;
    use crate::mesh::generate_eye_mesh;
    use crate::progress::Progress;
    assert_eq!(Scene::porcine_default().zonules.pretension.si(), 0.0);
    let without_key = default_text()
        .lines()
        .filter(|l| !l.starts_with("pretension ="))
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(load_str(&without_key).unwrap().zonules.pretension.si(), 0.0);
    let text = default_text().replace("pretension = \"0 kPa\"", "pretension = \"50 kPa\"");
    let scene = load_str(&text).unwrap();
    let mesh = generate_eye_mesh(&scene, MeshPreset::Coarse, &Progress::none()).unwrap();
    let geometry = EyeGeometry::from_scene(&scene).unwrap();
    let params = params_from_scene(&scene, &mesh, &geometry, None).unwrap();
    let mut regions: Vec<_> = params.prestress.iter().map(|p| p.region.as_str()).collect();
    regions.sort();
    assert_eq!(
        regions,
        ["zonule_anterior", "zonule_equatorial", "zonule_posterior"]
    );
    assert!(params.prestress.iter().all(|p| p.stress_pa == 5e4));
    let bad = default_text().replace("pretension = \"0 kPa\"", "pretension = \"-5 kPa\"");
    let err = load_str(&bad).unwrap_err().to_string();
    assert!(err.contains("zonules.pretension"), "{err}");
}

#[test]
fn a_gel_vitreous_defaults_to_a_liquid_and_reaches_the_vitreous_regions_only() {
    use crate::fsi::from_scene::params_from_scene;
    use crate::geometry::EyeGeometry;
    use crate::mesh::generate_eye_mesh;
    use crate::progress::Progress;
    use crate::scene::keys::set_si;
    let base = Scene::porcine_default();
    assert_eq!(base.fluids.vitreous.shear_modulus.si(), 0.0);
    assert_eq!(base.fluids.aqueous.shear_modulus.si(), 0.0);
    let scene = set_si(&base, "fluids.vitreous.shear_modulus", 5.0).unwrap();
    let mesh = generate_eye_mesh(&scene, MeshPreset::Coarse, &Progress::none()).unwrap();
    let geometry = EyeGeometry::from_scene(&scene).unwrap();
    let params = params_from_scene(&scene, &mesh, &geometry, None).unwrap();
    assert!(!params.gel.is_empty());
    for g in &params.gel {
        assert!(g.region.to_lowercase().contains("vitreous"), "{}", g.region);
        assert_eq!(g.shear_modulus_pa, 5.0);
    }
    // a liquid scene carries no gel, and a negative modulus is refused by name
    let liquid = params_from_scene(&base, &mesh, &geometry, None).unwrap();
    assert!(liquid.gel.is_empty());
    let err = set_si(&base, "fluids.vitreous.shear_modulus", -1.0)
        .unwrap_err()
        .to_string();
    assert!(err.contains("fluids.vitreous.shear_modulus"), "{err}");
}
