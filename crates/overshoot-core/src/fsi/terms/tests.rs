//! The registry's contract: every term is reachable by name, documents
//! its scene keys with a unit the scene knows, is neutral by default, and
//! the reduced model's guard follows each term's own support.

use super::*;
use crate::fsi::params::{Gravity, RegionPrestress};
use crate::scene::keys::{get_si, si_unit};

#[test]
fn every_term_is_listed_once_with_scene_keys_the_default_scene_has() {
    let scene = Scene::porcine_default();
    for (i, e) in TERMS.iter().enumerate() {
        assert!(TERMS[..i].iter().all(|o| o.name != e.name), "{}", e.name);
        assert_eq!(entry(e.name).map(|x| x.name), Some(e.name));
        assert!(
            !e.summary.is_empty() && !e.scene_keys.is_empty(),
            "{}",
            e.name
        );
        for k in e.scene_keys {
            get_si(&scene, k.key).unwrap_or_else(|err| panic!("{}: {err}", k.key));
            assert_eq!(si_unit(&scene, k.key).expect("unit"), k.unit, "{}", k.key);
            assert!(!k.help.is_empty());
        }
    }
    assert!(entry("no such term").is_none());
}

#[test]
fn neutral_parameters_build_no_term_and_set_ones_build_theirs() {
    let mesh = crate::fem::test_meshes::rectangle(
        4,
        2,
        4e-3,
        1e-3,
        vec![crate::fem::test_meshes::region(
            "zonule_band",
            crate::mesh::RegionKind::Solid,
        )],
        |_| 0,
    );
    let mut p = FsiParams::default();
    assert!(active_terms(&mesh, &p).is_empty());
    p.gravity = Some(Gravity {
        accel_m_s2: [0.0, -9.81],
        ramp_s: 0.0,
    });
    p.prestress = vec![RegionPrestress {
        region: "zonule_band".into(),
        stress_pa: 2e3,
    }];
    let names: Vec<_> = active_terms(&mesh, &p).iter().map(|t| t.name()).collect();
    assert_eq!(names, ["pretension", "gravity"]);
    let terms = active_terms(&mesh, &p);
    assert_eq!(supplied_flows(&terms), ["gravity_work_j"]);
    assert_eq!(
        reduced_refusal(&mesh, &p),
        Some(("gravity", "gravity is not projected"))
    );
    p.gravity = None;
    assert_eq!(reduced_refusal(&mesh, &p), None, "pretension is projected");
}

#[test]
fn a_scene_reaches_the_terms_through_their_own_scene_values() {
    use crate::fsi::from_scene::params_from_scene;
    use crate::geometry::EyeGeometry;
    use crate::mesh::generate_eye_mesh;
    use crate::progress::Progress;
    use crate::scene::MeshPreset;
    let scene = Scene::porcine_default();
    let geometry = EyeGeometry::from_scene(&scene).expect("geometry");
    let mesh = generate_eye_mesh(&scene, MeshPreset::Coarse, &Progress::none()).expect("mesh");
    let base = params_from_scene(&scene, &mesh, &geometry, None).expect("params");
    assert!(
        base.gravity.is_none(),
        "the study's stage: gravity normal to the plane"
    );
    let tilted = crate::scene::keys::set_si(&scene, "effects.gravity", 2.0).expect("set");
    let p = params_from_scene(&tilted, &mesh, &geometry, None).expect("params");
    let g = p.gravity.expect("gravity on").accel_m_s2;
    assert!(g[0].abs() < 1e-12 && (g[1] + 2.0).abs() < 1e-12, "{g:?}");
    let taut = crate::scene::keys::set_si(&scene, "zonules.pretension", 3e3).expect("set");
    let p = params_from_scene(&taut, &mesh, &geometry, None).expect("params");
    assert!(!p.prestress.is_empty());
    assert!(
        p.prestress
            .iter()
            .all(|r| r.stress_pa == 3e3 && r.region.contains("zonule"))
    );
}
