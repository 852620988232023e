//! Geometry tests: the default eye, exact areas against independent
//! integrals, the conic solutions, and impossible geometry refused.

use super::*;
use crate::scene::Scene;

fn default_geometry() -> EyeGeometry {
    EyeGeometry::from_scene(&Scene::porcine_default()).expect("default eye builds")
}

/// Simpson's rule with `n` (even) panels.
fn simpson(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn default_eye_has_the_expected_landmarks() {
    let g = default_geometry();
    let p = g.probes;
    // Axial length 23.87 mm (scene comment): apex A at 12.67 mm above the centre.
    assert!(
        (p.a.y + 11.2e-3 - 23.87e-3).abs() < 0.01e-3,
        "A = {}",
        p.a.y
    );
    assert!((p.a.y - p.b.y - 0.9e-3).abs() < 1e-12);
    assert!((p.b.y - p.d.y - 2.0e-3).abs() < 1e-12);
    assert!((p.d.y - p.e.y - 7.4e-3).abs() < 1e-12);
    assert!((p.d.y - p.c.y - 3.0e-3).abs() < 1e-12);
    let lens = g.lens_surfaces();
    assert!(lens.anterior.radius_m > 0.0 && lens.posterior.radius_m < 0.0);
    // Both lens conics reach the equator at ±5 mm.
    for (s, depth) in [(lens.anterior, 3.0e-3), (lens.posterior, 4.4e-3)] {
        assert!((s.sag_m(5e-3).unwrap() - depth).abs() < 1e-15);
        assert_eq!(s.semi_diameter_m, 5e-3);
    }
    let cornea = g.cornea_surfaces();
    assert_eq!(cornea.anterior.vertex_y_m, p.a.y);
    assert_eq!(cornea.posterior.vertex_y_m, p.b.y);
    assert_eq!(g.rotation_center, nalgebra::Point2::origin());
    let names: Vec<&str> = g.regions.iter().map(|r| r.id.name()).collect();
    assert_eq!(
        names,
        [
            "cornea",
            "sclera",
            "ciliary_body",
            "lens",
            "zonule_anterior",
            "zonule_equatorial",
            "zonule_posterior",
            "aqueous",
            "petit_canal",
            "vitreous"
        ]
    );
    let loops = |id: RegionId| g.regions.iter().find(|r| r.id == id).unwrap().loops.len();
    assert_eq!(loops(RegionId::Lens), 1);
    assert_eq!(loops(RegionId::CiliaryBody), 2);
    assert_eq!(loops(RegionId::ZonuleAnterior), 2);
    assert_eq!(loops(RegionId::PetitCanal), 4);
}

#[test]
fn exact_areas_match_independent_integrals() {
    let g = default_geometry();
    let areas = g.region_areas_m2();
    for (name, a) in &areas {
        assert!(*a > 0.0, "{name} has area {a}");
    }
    // Whole section: the disc plus the corneal cap outside it.
    let r_o = g.sclera_outer_radius_m;
    let ca = g.cornea_surfaces().anterior;
    let x_l = ca.semi_diameter_m;
    let cap = simpson(-x_l, x_l, 20_000, |x| {
        ca.vertex_y_m - ca.sag_m(x.abs()).unwrap() - (r_o * r_o - x * x).sqrt()
    });
    let total: f64 = areas.values().sum();
    let expected = std::f64::consts::PI * r_o * r_o + cap;
    assert!(
        (total - expected).abs() < 1e-11 * expected,
        "{total} vs {expected}"
    );
    // Lens: between the two conics.
    let l = g.lens_surfaces();
    let lens = simpson(-5e-3, 5e-3, 200_000, |x| {
        let top = l.anterior.vertex_y_m - l.anterior.sag_m(x.abs()).unwrap_or(3e-3);
        let bottom = l.posterior.vertex_y_m + l.posterior.sag_m(x.abs()).unwrap_or(4.4e-3);
        top - bottom
    });
    // Simpson converges slowly at the equator (vertical tangent): 1e-6 relative.
    assert!(
        (areas["lens"] - lens).abs() < 1e-6 * lens,
        "{} vs {lens}",
        areas["lens"]
    );
    // Zonule bands are ≈ 50 µm × length: between 1 and 3 mm long each.
    for z in ["zonule_anterior", "zonule_equatorial", "zonule_posterior"] {
        let len = areas[z] / (2.0 * 50e-6);
        assert!(len > 1.0e-3 && len < 3.0e-3, "{z}: {len}");
    }
}

#[test]
fn polygon_areas_converge_to_the_exact_ones() {
    let g = default_geometry();
    let exact = g.region_areas_m2();
    let err_at = |h: f64| {
        let d = g.discretize(&|_| h);
        let poly = d.region_areas_m2(&g);
        poly.iter()
            .map(|(k, a)| ((a - exact[k]) / exact[k]).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err_at(2e-4), err_at(1e-4));
    assert!(e2 < e1 && e2 < 1e-3, "{e1} {e2}");
    // Second order: halving h divides the error by about 4.
    assert!(e1 / e2 > 3.0, "{e1} / {e2}");
}

fn refused(edit: impl Fn(&mut Scene)) -> GeometryError {
    let mut s = Scene::porcine_default();
    edit(&mut s);
    EyeGeometry::from_scene(&s).expect_err("geometry should be refused")
}

#[test]
fn impossible_geometry_is_refused_with_the_field() {
    let e = refused(|s| s.geometry.zonule_span = s.geometry.zonule_span.with_si(2.9e-3));
    assert_eq!(e.field, "geometry.zonule_span", "{e}");
    assert!(e.reason.contains("0.1 mm"), "{e}");
    let e = refused(|s| {
        s.geometry.lens_anterior_depth = s.geometry.lens_anterior_depth.with_si(3.3e-3)
    });
    assert_eq!(e.field, "geometry.lens_anterior_depth", "{e}");
    let e = refused(|s| {
        s.geometry.lens_equatorial_diameter = s.geometry.lens_equatorial_diameter.with_si(21e-3)
    });
    assert_eq!(e.field, "geometry.lens_equatorial_diameter", "{e}");
    let e = refused(|s| {
        s.zonules.ciliary_attachment_spacing = s.zonules.ciliary_attachment_spacing.with_si(2.5e-3)
    });
    assert_eq!(e.field, "zonules.ciliary_attachment_spacing", "{e}");
    let e =
        refused(|s| s.zonules.anterior_attachment = s.zonules.anterior_attachment.with_si(9e-3));
    assert_eq!(e.field, "zonules.anterior_attachment", "{e}");
    let e = refused(|s| {
        s.geometry.cornea_central_thickness = s.geometry.cornea_central_thickness.with_si(2.5e-3)
    });
    assert_eq!(e.field, "geometry.cornea_central_thickness", "{e}");
    // A lens pushed into the cornea.
    let e = refused(|s| {
        s.geometry.anterior_chamber_depth = s.geometry.anterior_chamber_depth.with_si(0.5e-3);
        s.geometry.cornea_posterior_radius = s.geometry.cornea_posterior_radius.with_si(3.5e-3);
    });
    assert_eq!(e.field, "geometry.anterior_chamber_depth", "{e}");
}

#[test]
fn inconsistent_scene_fails_to_load_with_line_and_field() {
    let text = crate::scene::PORCINE_EX_VIVO_2024_TOML
        .replace("zonule_span = \"1.5 mm\"", "zonule_span = \"2.9 mm\"");
    let err = Scene::from_toml_str(&text, std::path::Path::new("eye.toml")).unwrap_err();
    let line = text
        .lines()
        .position(|l| l.starts_with("zonule_span"))
        .unwrap()
        + 1;
    let msg = err.to_string();
    assert!(
        msg.contains(&format!("eye.toml:{line}: geometry.zonule_span")),
        "{msg}"
    );
    assert!(matches!(err, crate::scene::SceneError::Inconsistent { .. }));
}
